//! splashdown: weakly compressible SPH for rigid bodies slamming into water.
//!
//! The modules depend on each other in one direction only (`tests/architecture.rs` holds the
//! list and fails on a back-reference):
//!
//! ```text
//! main (CLI) ──> run ──> setup ──> bodies ──> config ──> theory ──> sph ──> error
//!    │            ├────> io ─────────────────────┘                  ↑
//!    │            └────> parallel ──────────────────────────────────┤
//!    └─────────> post ──> io                                       (all)
//! ```
//!
//! `sph` knows no case file, rapier or recording; `post` needs no rapier type (a recording
//! holds the body extents its metrics use). [`geometry`] (polygon sections) uses only `sph`'s
//! scalar type and serves `config`, `bodies` and `post`.
//!
//! - [`sph`]: the fluid core, written once for 2D and 3D (`Simulation<2>`, `Simulation<3>`):
//!   kernels, equation of state, the particle store, neighbour search, the pair loop and its
//!   physics terms (one per file), wall models, time integration.
//! - [`config`]: the case file ([`config::Case`]): serde types, validation, and the numbers
//!   derived from them (h, c₀, domain).
//! - [`bodies`]: rigid bodies: shapes and meshes (loaded once), seeding with boundary
//!   particles, the rapier world (all rapier/parry/glam code in [`bodies::rapier_edge`]) and the
//!   coupling with the fluid each step.
//! - [`setup`]: builds a [`Simulation`] from a case.
//! - [`io`]: MCAP recording, viewer topics, reading recordings back, CSV export.
//! - [`post`]: analysis against the shipped reference curves: `compare` and `plot`.
//! - [`parallel`]: the processes a run is shared among (one, or MPI's with the `mpi`
//!   feature) and the reductions over them; the decomposition itself is [`sph::domain`].
//! - [`run`]: steps a case to its end while recording.

pub mod bodies;
pub mod config;
pub mod error;
pub mod geometry;
pub mod io;
pub mod parallel;
pub mod post;
pub mod run;
pub mod setup;
pub mod sph;
pub mod sweep;
pub mod theory;

pub use config::Case;
pub use error::{CaseError, Error};
pub use sph::simulation::Simulation;
