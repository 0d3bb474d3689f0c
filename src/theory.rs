//! Water-entry theory that the defaults and checks use: Wagner's contact-point speeds and the
//! duration of an impact. (The reference curves a run is compared with are in
//! [`crate::post::reference`].)

use crate::sph::math::Real;
use std::f64::consts::{FRAC_PI_2, PI};

/// Wagner's contact-point speed of a 2D wedge of deadrise β entering at V (m/s):
/// dc/dt = (π/2) V / tan β [Wagner 1932], the speed of the jet root.
pub fn wagner_contact_speed_2d(v: Real, deadrise_deg: Real) -> Real {
    FRAC_PI_2 * v / deadrise_deg.to_radians().tan()
}

/// Wagner's contact-line speed of a cone of deadrise β entering at V (m/s): the wetted radius
/// a = (4/π) V t / tan β (cases/reference/axisymmetric_entry_theory.csv), so
/// da/dt = (4/π) V / tan β.
pub fn wagner_contact_speed_axisymmetric(v: Real, deadrise_deg: Real) -> Real {
    4.0 / PI * v / deadrise_deg.to_radians().tan()
}

/// Time for Wagner's wetted half-width of a wedge (or 2D cone section) of deadrise β entering
/// at V to reach its knuckles at half-breadth b: T = b tan β / ((π/2) V) (s).
pub fn wagner_wedge_impact_duration(half_breadth: Real, deadrise_deg: Real, v: Real) -> Real {
    half_breadth / wagner_contact_speed_2d(v, deadrise_deg)
}

/// Time for the wetted radius of a cone of deadrise β entering at V to reach its base radius R:
/// T = R tan β / ((4/π) V) (s).
pub fn wagner_cone_impact_duration(radius: Real, deadrise_deg: Real, v: Real) -> Real {
    radius / wagner_contact_speed_axisymmetric(v, deadrise_deg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contact_speed_of_a_45_degree_wedge_is_pi_over_two_v() {
        assert!((wagner_contact_speed_2d(2.0, 45.0) - PI).abs() < 1e-12);
        assert!((wagner_contact_speed_axisymmetric(PI, 45.0) - 4.0).abs() < 1e-12);
        // 30°, b = 0.1 m, V = 5 m/s: T = 0.1·tan30°/(π/2·5).
        let t = wagner_wedge_impact_duration(0.1, 30.0, 5.0);
        assert!((t - 0.1 * (30f64).to_radians().tan() / (FRAC_PI_2 * 5.0)).abs() < 1e-15);
    }
}
