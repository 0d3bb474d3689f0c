//! After a run: series analysis ([`analysis`]), the shipped reference curves ([`reference`]),
//! error metrics against them ([`compare`]) and figures ([`plot`]). Reads recordings only; no
//! rapier type is needed here (the recording holds the body data that the metrics use).

pub mod analysis;
pub mod compare;
pub mod plot;
pub mod reference;
