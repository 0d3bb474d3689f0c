//! The library's error type.

type Real = f64;
use std::path::PathBuf;

/// A problem in a case file: the JSON path of the offending value and what is wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct CaseError {
    /// JSON path such as `fluid.blocks[0].max` (`.` for the document itself).
    pub path: String,
    pub message: String,
}

impl CaseError {
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            message: message.into(),
        }
    }
}

/// Which check stopped a run.
#[derive(Debug, Clone, PartialEq)]
pub enum GuardKind {
    /// A field is NaN or infinite.
    NotFinite { quantity: &'static str },
    /// A particle left the domain box.
    LeftDomain {
        position: [Real; 3],
        lo: [Real; 3],
        hi: [Real; 3],
    },
    /// Density outside the band [lo, hi] (kg/m³).
    DensityBand { rho: Real, lo: Real, hi: Real },
    /// The time step fell below the floor.
    TimeStepCollapse { dt: Real, floor: Real },
    /// A fluid particle is inside a body thinner than the kernel support: the fluid passes
    /// through it.
    InsideThinBody {
        body: String,
        position: [Real; 3],
        depth: Real,
        thickness: Real,
    },
}

impl std::fmt::Display for GuardKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GuardKind::NotFinite { quantity } => write!(f, "{quantity} is not finite"),
            GuardKind::LeftDomain { position, lo, hi } => write!(
                f,
                "position ({:.4}, {:.4}, {:.4}) m left the domain [({:.3}, {:.3}, {:.3}), ({:.3}, {:.3}, {:.3})] m",
                position[0], position[1], position[2], lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
            ),
            GuardKind::DensityBand { rho, lo, hi } => {
                write!(f, "density {rho:.3} kg/m³ is outside the band [{lo:.1}, {hi:.1}] kg/m³")
            }
            GuardKind::TimeStepCollapse { dt, floor } => {
                write!(f, "time step {dt:.3e} s fell below the floor {floor:.3e} s")
            }
            GuardKind::InsideThinBody {
                body,
                position,
                depth,
                thickness,
            } => write!(
                f,
                "position ({:.4}, {:.4}, {:.4}) m is {depth:.2e} m inside body {body}, which is {thickness:.4} m thick: the fluid \
                 is passing through it. Likely cause: a body thinner than the kernel support, across \
                 which the fluid on its two sides interacts (`check` warns); make it thicker than the \
                 support or refine dp around it",
                position[0], position[1], position[2]
            ),
        }
    }
}

/// Everything the library can fail with.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("case file {}: {source}", file.display())]
    Case {
        file: PathBuf,
        #[source]
        source: CaseError,
    },
    #[error("invalid case: {0}")]
    CaseValue(#[from] CaseError),
    #[error("run stopped at step {step}, t = {time:.6} s, particle {particle} ({kind}): {what}")]
    Guard {
        step: u64,
        time: Real,
        particle: u32,
        kind: String,
        what: GuardKind,
    },
    /// The I/O error's message is part of this one's (not repeated as a source).
    #[error("{context}: {io}")]
    Io { context: String, io: std::io::Error },
    #[error("plotting {path}: {message}")]
    Plot { path: String, message: String },
    #[error("recording {context}: {message}")]
    Record { context: String, message: String },
    #[error("body {body}: {message}")]
    Body { body: String, message: String },
    /// A decomposed run's particles no longer add up to the scene (a bug, not a fault of the
    /// case): the census after a redistribution against the one at the start.
    #[error("step {step}: the ranks hold {found}, the scene has {expected}")]
    Decomposition {
        step: u64,
        found: String,
        expected: String,
    },
    /// A fault another process of the run found (its own message; the run stopped on every
    /// rank at the same step).
    #[error("{message} (on rank {rank})")]
    OnRank { rank: usize, message: String },
    /// A SIMD path that cannot be used (named by `SPLASHDOWN_SIMD`).
    #[error("{message}")]
    Simd { message: String },
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
