//! Recordings: MCAP writing ([`record`]), viewer topics ([`scene`]), reading back
//! ([`replay`]) and CSV export ([`export`]).

pub mod export;
pub mod record;
pub mod replay;
pub mod scene;
