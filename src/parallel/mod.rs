//! One simulation over several processes: the communicator a run talks through, one process
//! ([`Single`]) or MPI ([`mpi::MpiComm`], with the `mpi` feature), and the reductions the run
//! makes through it. Every reduction that sums gathers every rank's values and adds them in
//! rank order on every rank, so the result is the same on every rank and from run to run (an
//! MPI reduction may add in any order).
//!
//! The step itself does not communicate: after each step the run reduces what the step left
//! per rank (the bodies' wrench, the time step, a fault) and moves the particles to their
//! owners (`Simulation::emigrants`, `Simulation::settle`); see `sph::domain` for the decomposition.

#[cfg(feature = "mpi")]
pub mod mpi;

use crate::sph::math::Real;

/// The processes of a run. All calls are collective: every rank makes the same calls in the
/// same order.
pub trait Comm: std::fmt::Debug {
    /// This process's rank, 0-based.
    fn rank(&self) -> usize;
    /// Processes in the run.
    fn size(&self) -> usize;
    /// Every rank's bytes, in rank order.
    fn all_gather(&self, mine: &[u8]) -> Vec<Vec<u8>>;
    /// Every rank's bytes, in rank order, when every rank sends as many (one call: the
    /// step's status, the reductions).
    fn all_gather_same(&self, mine: &[u8]) -> Vec<Vec<u8>> {
        self.all_gather(mine)
    }
    /// Sends `outgoing[q]` to rank q and returns what each rank sent this one, in rank order.
    fn all_to_all(&self, outgoing: &[Vec<u8>]) -> Vec<Vec<u8>>;
    /// [`Comm::all_to_all`] when this rank knows how many bytes each rank sends it
    /// (`expected[q]`; one call: the halo's refresh).
    fn all_to_all_known(&self, outgoing: &[Vec<u8>], expected: &[usize]) -> Vec<Vec<u8>> {
        let got = self.all_to_all(outgoing);
        debug_assert!(got.iter().map(Vec::len).eq(expected.iter().copied()));
        got
    }
    /// Stops every process of the run at once (after a fault this rank cannot report).
    fn abort(&self, code: i32) -> !;
}

/// A run in one process.
#[derive(Debug, Default, Clone, Copy)]
pub struct Single;

impl Comm for Single {
    fn rank(&self) -> usize {
        0
    }
    fn size(&self) -> usize {
        1
    }
    fn all_gather(&self, mine: &[u8]) -> Vec<Vec<u8>> {
        vec![mine.to_vec()]
    }
    fn all_to_all(&self, outgoing: &[Vec<u8>]) -> Vec<Vec<u8>> {
        assert_eq!(outgoing.len(), 1);
        vec![outgoing[0].clone()]
    }
    fn abort(&self, code: i32) -> ! {
        std::process::exit(code)
    }
}

/// Little-endian bytes of floats.
pub fn to_bytes(v: &[Real]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Floats from [`to_bytes`]'s bytes.
pub fn from_bytes(b: &[u8]) -> Vec<Real> {
    b.chunks_exact(8)
        .map(|c| Real::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect()
}

/// Element-wise sum over the ranks, added in rank order (the same on every rank).
pub fn sum(comm: &dyn Comm, v: &mut [Real]) {
    if comm.size() == 1 {
        return;
    }
    let all = comm.all_gather_same(&to_bytes(v));
    v.fill(0.0);
    for b in &all {
        for (x, y) in v.iter_mut().zip(from_bytes(b)) {
            *x += y;
        }
    }
}

/// Element-wise minimum over the ranks.
pub fn min(comm: &dyn Comm, v: &mut [Real]) {
    if comm.size() == 1 {
        return;
    }
    for b in comm.all_gather_same(&to_bytes(v)) {
        for (x, y) in v.iter_mut().zip(from_bytes(&b)) {
            *x = x.min(y);
        }
    }
}

/// The first rank's message among those that have one (every rank gets the same).
pub fn first_message(comm: &dyn Comm, mine: Option<&str>) -> Option<(usize, String)> {
    if comm.size() == 1 {
        return mine.map(|m| (0, m.to_string()));
    }
    let bytes = match mine {
        Some(m) => [&[1u8][..], m.as_bytes()].concat(),
        None => vec![0u8],
    };
    comm.all_gather(&bytes)
        .into_iter()
        .enumerate()
        .find(|(_, b)| b.first() == Some(&1))
        .map(|(r, b)| (r, String::from_utf8_lossy(&b[1..]).into_owned()))
}
