//! `splashdown check` proposes a refinement for a uniform impact case (issue 11 item 3):
//! `Case::refinement_proposal`, with the rule of `PROPOSED_COARSE_FRACTION` and
//! `PROPOSED_MARGIN_HALF_WIDTHS`. On the shipped uniform cases it must give back the refinement
//! of the shipped refined cases that were measured against them.

use splashdown::config::{PROPOSED_COARSE_FRACTION, PROPOSED_MARGIN_HALF_WIDTHS};
use splashdown::Case;

fn case(text: &str) -> Case {
    Case::from_json(text).unwrap()
}

#[test]
fn proposal_for_the_zhao_drop_is_the_shipped_refined_case() {
    let uniform = case(include_str!(
        "../cases/zhao1996_wedge30_measured_velocity_2d.json"
    ));
    let refined = case(include_str!(
        "../cases/zhao1996_wedge30_measured_velocity_refined_2d.json"
    ));
    let p = uniform.refinement_proposal().expect("a proposal");
    assert_eq!(p.body, "wedge");
    assert_eq!(p.levels, refined.refinement[0].levels);
    assert!((p.particle_spacing - refined.particle_spacing).abs() < 1e-12);
    assert!((p.margin - refined.refinement[0].margin).abs() < 1e-12);
    assert!(p.particles < 0.1 * p.particles_now, "{p}");
    // The rule: tank dp at most b/20 with b = 0.25 m, margin 0.4 b.
    assert!(p.particle_spacing <= PROPOSED_COARSE_FRACTION * 0.25 + 1e-12);
    assert!((p.margin - PROPOSED_MARGIN_HALF_WIDTHS * 0.25).abs() < 1e-12);
    let text = p.to_string();
    assert!(text.contains("\"around_body\": \"wedge\""), "{text}");
}

#[test]
fn proposal_for_the_10_degree_wedge_has_the_shipped_levels() {
    let uniform = case(include_str!("../cases/wedge10_constant_speed_2d.json"));
    let refined = case(include_str!(
        "../cases/wedge10_constant_speed_refined_2d.json"
    ));
    let p = uniform.refinement_proposal().expect("a proposal");
    assert_eq!(p.levels, refined.refinement[0].levels);
    assert!((p.particle_spacing - refined.particle_spacing).abs() < 1e-12);
}

#[test]
fn no_proposal_where_there_is_nothing_to_refine() {
    // Already refined; no body; dp too coarse for even one level (b/20 = 12.5 mm).
    let refined = case(include_str!(
        "../cases/zhao1996_wedge30_measured_velocity_refined_2d.json"
    ));
    assert_eq!(refined.refinement_proposal(), None);
    let dam = case(include_str!("../cases/dam_break_2d.json"));
    assert_eq!(dam.refinement_proposal(), None);
    let mut coarse = case(include_str!(
        "../cases/zhao1996_wedge30_measured_velocity_2d.json"
    ));
    coarse.particle_spacing = 0.01;
    assert_eq!(coarse.refinement_proposal(), None);
}
