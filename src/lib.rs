//! splashdown: weakly compressible SPH for rigid bodies slamming into water.
//!
//! The fluid core is written once for 2D and 3D (`Simulation<2>`, `Simulation<3>`). A case
//! file ([`case::Case`]) describes the scene; [`run::run_case`] steps it and records the
//! histories to MCAP ([`record`]).

pub mod analysis;
pub mod case;
pub mod compare;
pub mod eos;
pub mod error;
pub mod export;
pub mod integrator;
pub mod interactions;
pub mod kernel;
pub mod lanes;
pub mod math;
pub mod neighbours;
pub mod particles;
pub mod physics;
pub mod plot;
pub mod probes;
pub mod record;
pub mod reference;
pub mod replay;
pub mod run;
pub mod scene;
pub mod simulation;
pub mod sweep;
pub mod walls;

pub use case::Case;
pub use error::{CaseError, Error};
pub use simulation::Simulation;
pub mod body;
