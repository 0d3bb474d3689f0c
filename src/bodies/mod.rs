//! Rigid bodies in the fluid: shapes and meshes ([`rapier_edge::BodyShape`], loaded once per
//! body), seeding with boundary particles ([`seeding`]) and the spreading of their forces over the
//! surface for the load readout ([`load_spread`]), the rapier world and the coupling with
//! the fluid each step ([`coupling`]). All rapier/parry/glam code lives in [`rapier_edge`].
//!
//! A body's boundary particles keep body-frame coordinates; each step they are placed from the
//! body's pose, with velocity v + ω × r. The fluid's force on them, summed per body, is handed
//! to rapier, which moves the body.

pub mod coupling;
pub mod load_spread;
pub mod rapier_edge;
pub mod seeding;
