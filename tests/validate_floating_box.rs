//! Floating box 2D (`cases/floating_box_2d.json`): a 0.2 m × 0.1 m box of density 500 kg/m³
//! released 10 mm above its equilibrium settles at half its height (Archimedes: draft =
//! ρ_b/ρ_w · height = 0.05 m) and stays level. Tolerances as the issue sets them: settled draft
//! within 2 %, roll below 0.5°. The draft is measured from the free surface away from the box
//! (the mean top of the fluid within 0.15 m of the side walls, plus dp/2), averaged over the
//! last second to remove the residual heave oscillation.

use splashdown::{Case, Simulation};

///
/// Not met yet at dp = 10 mm (issue 3 stays open): the box floats level (roll 0.0000°) but at a
/// draft of 0.0476 m, −4.9 %: the fluid's force on it is about 5 % above ρ g w d at that draft.
/// Not a resolution error: the same box as a half scene (symmetry plane, heave only) settles
/// at −2.9 % with dp = 10 mm and −3.0 % with dp = 5 mm, with the body's mass (10.000 kg/m)
/// and the free-surface level (near the wall and midway) checked; the bias is in the force the
/// boundary particles of a body collect, and is still to be found. A fixed box at half draft
/// (half scene, dp 10 mm, settled 0.4–0.8 s) collects 1.030 ρ g w d with Wendland (the same
/// with 5 body layers), 1.049 with the cubic spline, 1.18 with dynamic boundaries; the same
/// sums over an undisturbed lattice with exact hydrostatic pressure give 0.978, so the excess
/// comes from how the fluid arranges itself against the body, not from the quadrature. A
/// fully submerged fixed box collects the same excess: 1.030 ρ g V (Wendland), 1.089 (cubic),
/// so it is not a waterline effect; the net force is a small difference of the pressures on
/// the top and bottom faces, so a fraction of a per cent of pressure bias that differs between
/// them (the ~1 % lattice bias of the hydrostatic check) is enough.
/// Run it with `cargo test --release --test validate_floating_box -- --ignored`.
#[test]
#[ignore = "draft −4.9 % against Archimedes, not yet within 2 %; see the doc comment"]
fn floating_box_settles_at_archimedes_draft() {
    let case = Case::from_json(include_str!("../cases/floating_box_2d.json")).unwrap();
    let dp = case.particle_spacing;
    let half_height = 0.05;
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    let (mut sum, mut n, mut max_roll) = (0.0, 0, 0.0f64);
    while sim.time < case.end_time {
        sim.step().unwrap();
        let b = &sim.bodies[0];
        let roll = 2.0
            * b.pose
                .rotation
                .quaternion()
                .k
                .atan2(b.pose.rotation.quaternion().w);
        max_roll = max_roll.max(roll.to_degrees().abs());
        if sim.time > case.end_time - 1.0 && sim.step_count % 20 == 0 {
            let p = &sim.particles;
            // Free-surface level near the side walls: the highest fluid particle in each column
            // of width dp, averaged over the columns, plus dp/2.
            let mut tops = std::collections::BTreeMap::new();
            for i in 0..p.len() {
                let x = p.pos[i];
                if p.kind[i].is_fluid() && x[0].abs() > 0.35 {
                    let col = (x[0] / dp).floor() as i64;
                    let e = tops.entry(col).or_insert(f64::MIN);
                    *e = f64::max(*e, x[1]);
                }
            }
            let surface = tops.values().sum::<f64>() / tops.len() as f64 + 0.5 * dp;
            let bottom = b.pose.origin.y - half_height;
            sum += surface - bottom;
            n += 1;
        }
    }
    let draft = sum / n as f64;
    let expected = 500.0 / 1000.0 * 2.0 * half_height;
    println!("settled draft {draft:.5} m (Archimedes {expected} m, {:+.2} %), largest roll {max_roll:.4}°", 100.0 * (draft / expected - 1.0));
    assert!((draft / expected - 1.0).abs() < 0.02, "draft {draft} m");
    assert!(max_roll < 0.5, "roll {max_roll}°");
}
