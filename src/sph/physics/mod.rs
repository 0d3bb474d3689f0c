//! One physics term per function, each evaluated for one pair (i, j) inside the pair loop of
//! [`crate::sph::pairs`]. Notation: r_ij = r_i − r_j, v_ij = v_i − v_j, ∇_i W_ij = F r_ij
//! (see [`crate::sph::kernel`]), η² = 0.01 h².

pub mod continuity;
pub mod damping;
pub mod density_diffusion;
pub mod energy;
pub mod momentum;
pub mod riemann;
pub mod shepard;
pub mod shifting;
pub mod viscosity;
pub mod xsph;
