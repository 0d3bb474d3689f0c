//! The fluid core: weakly compressible SPH, dimension-generic (`D` = 2 or 3).
//!
//! It knows nothing of case files, rapier or recordings: a [`simulation::Simulation`] is built
//! by [`crate::setup`], and rigid bodies reach it only as [`rigid::BodyState`]s moved by a
//! [`rigid::BodyDynamics`] implementation ([`crate::bodies`]).

pub mod clock;
pub mod domain;
pub mod energy;
pub mod eos;
pub mod guards;
pub(crate) mod instances;
pub mod integrator;
pub mod kernel;
pub mod lanes;
pub mod math;
pub mod mirror;
pub mod neighbours;
pub mod pairs;
pub mod particles;
pub mod physics;
pub mod probes;
pub mod refinement;
pub mod rigid;
pub mod simulation;
pub mod staggered;
pub mod walls;
