//! Signal arithmetic on `(t, value)` histories, shared by the comparisons and the tests:
//! moving averages, peaks, interpolation, straight-line fits and crossing times.

/// A centred moving average over `window` seconds.
pub fn smooth(samples: &[(f64, f64)], window: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(samples.len());
    let (mut lo, mut hi, mut sum) = (0usize, 0usize, 0.0);
    for &(t, _) in samples {
        while hi < samples.len() && samples[hi].0 <= t + 0.5 * window {
            sum += samples[hi].1;
            hi += 1;
        }
        while samples[lo].0 < t - 0.5 * window {
            sum -= samples[lo].1;
            lo += 1;
        }
        out.push((t, sum / (hi - lo) as f64));
    }
    out
}

/// The sample with the largest value, (t, value); None for an empty history.
pub fn peak(samples: &[(f64, f64)]) -> Option<(f64, f64)> {
    samples
        .iter()
        .copied()
        .reduce(|a, b| if b.1 > a.1 { b } else { a })
}

/// The centre of the peak plateau: the time-weighted mean of the times at which the history is
/// at `fraction` of its largest value or above (each sample weighted by half the interval to
/// either neighbour, so that an uneven time step does not bias it); None for an empty history.
///
/// A flat-topped history with a small oscillation on its top (an SPH force, whose 1 ms mean
/// still carries a ±2–3 % ripple of about 2 ms period on the Zhao 1996 drop) has its maximum on
/// whichever crest is highest, so the time of the maximum jumps by a ripple period when the
/// force changes by a fraction of a percent; the centre of the plateau does not.
pub fn plateau_centre(samples: &[(f64, f64)], fraction: f64) -> Option<f64> {
    let (_, top) = peak(samples)?;
    let level = fraction * top;
    let n = samples.len();
    let (mut sum_t, mut sum_w) = (0.0, 0.0);
    for (k, &(t, v)) in samples.iter().enumerate() {
        if v < level {
            continue;
        }
        let before = if k > 0 { t - samples[k - 1].0 } else { 0.0 };
        let after = if k + 1 < n { samples[k + 1].0 - t } else { 0.0 };
        let w = 0.5 * (before + after);
        sum_t += w * t;
        sum_w += w;
    }
    Some(if sum_w > 0.0 {
        sum_t / sum_w
    } else {
        peak(samples)?.0
    })
}

/// A piecewise-linear curve resampled every `step` over its own time range (a sparse digitised
/// reference made comparable with a run's history).
pub fn resample(samples: &[(f64, f64)], step: f64) -> Vec<(f64, f64)> {
    let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
        return Vec::new();
    };
    let n = ((last.0 - first.0) / step).floor() as usize;
    (0..=n)
        .filter_map(|k| {
            let t = first.0 + k as f64 * step;
            interp(samples, t).map(|v| (t, v))
        })
        .collect()
}

/// Linear interpolation at `t` (samples sorted by time); None outside their range.
pub fn interp(samples: &[(f64, f64)], t: f64) -> Option<f64> {
    let k = samples.partition_point(|s| s.0 < t);
    if k == 0 {
        return (samples.first()?.0 == t).then(|| samples[0].1);
    }
    let (a, b) = (samples[k - 1], *samples.get(k)?);
    Some(if b.0 > a.0 {
        a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
    } else {
        b.1
    })
}

/// Least-squares straight line v = slope·t + intercept through the samples with t in [t1, t2];
/// None with fewer than two.
pub fn linear_fit(samples: &[(f64, f64)], t1: f64, t2: f64) -> Option<(f64, f64)> {
    let (mut n, mut st, mut stt, mut sv, mut stv) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(t, v) in samples.iter().filter(|s| s.0 >= t1 && s.0 <= t2) {
        n += 1.0;
        st += t;
        stt += t * t;
        sv += v;
        stv += t * v;
    }
    let det = n * stt - st * st;
    if n < 2.0 || det <= 0.0 {
        return None;
    }
    let slope = (n * stv - st * sv) / det;
    Some((slope, (sv - slope * st) / n))
}

/// First time the history falls to `level` or below, interpolated between samples.
pub fn first_fall_to(samples: &[(f64, f64)], level: f64) -> Option<f64> {
    if samples.first()?.1 <= level {
        return Some(samples[0].0);
    }
    samples.windows(2).find_map(|w| {
        let (a, b) = (w[0], w[1]);
        (b.1 <= level).then(|| a.0 + (b.0 - a.0) * (a.1 - level) / (a.1 - b.1))
    })
}

/// First time the history rises above `level`.
pub fn first_rise_above(samples: &[(f64, f64)], level: f64) -> Option<f64> {
    samples.iter().find(|s| s.1 > level).map(|s| s.0)
}

/// Relative L2 difference ‖run − reference‖/‖reference‖ at the reference's sample times in
/// [t1, t2] where the run has values; None if no such sample.
pub fn relative_l2(run: &[(f64, f64)], reference: &[(f64, f64)], t1: f64, t2: f64) -> Option<f64> {
    let (mut num, mut den, mut n) = (0.0, 0.0, 0);
    for &(t, r) in reference.iter().filter(|s| s.0 >= t1 && s.0 <= t2) {
        if let Some(v) = interp(run, t) {
            num += (v - r) * (v - r);
            den += r * r;
            n += 1;
        }
    }
    (n > 0 && den > 0.0).then(|| (num / den).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_recovers_a_line() {
        let s: Vec<(f64, f64)> = (0..50)
            .map(|k| (k as f64 * 0.1, 3.0 * k as f64 * 0.1 - 2.0))
            .collect();
        let (a, b) = linear_fit(&s, 1.0, 4.0).unwrap();
        assert!((a - 3.0).abs() < 1e-12 && (b + 2.0).abs() < 1e-12);
    }

    #[test]
    fn crossing_and_interpolation() {
        let s = [(0.0, 1.0), (1.0, 0.0), (2.0, -1.0)];
        assert_eq!(first_fall_to(&s, 0.5), Some(0.5));
        assert_eq!(interp(&s, 1.5), Some(-0.5));
        assert_eq!(interp(&s, 2.5), None);
        assert_eq!(peak(&s), Some((0.0, 1.0)));
        let m = smooth(&[(0.0, 0.0), (1.0, 3.0), (2.0, 0.0)], 2.0);
        assert_eq!(m[1].1, 1.0);
        assert_eq!(relative_l2(&s, &s, 0.0, 2.0), Some(0.0));
    }

    #[test]
    fn plateau_centre_ignores_which_crest_is_highest() {
        // A top from 1 to 3 with a ripple whose highest crest is near its start.
        let s: Vec<(f64, f64)> = (0..=400)
            .map(|k| {
                let t = k as f64 * 0.01;
                let top = if (1.0..=3.0).contains(&t) { 1.0 } else { 0.5 };
                let ripple = 0.01 * (6.0 * t).cos() * (-0.2 * t).exp();
                (t, top + ripple)
            })
            .collect();
        assert!(peak(&s).unwrap().0 < 1.1);
        let c = plateau_centre(&s, 0.97).unwrap();
        assert!((c - 2.0).abs() < 0.01, "centre {c}");
        // Uneven sampling does not move it.
        let uneven: Vec<_> = s
            .iter()
            .enumerate()
            .filter(|(k, _)| k % 3 != 0 || *k < 200)
            .map(|(_, p)| *p)
            .collect();
        assert!((plateau_centre(&uneven, 0.97).unwrap() - 2.0).abs() < 0.01);
        let r = resample(&[(0.0, 0.0), (1.0, 2.0)], 0.25);
        assert_eq!(r.len(), 5);
        assert_eq!(r[2], (0.5, 1.0));
    }
}
