//! The MPI communicator (feature `mpi`, on the `mpi` crate): the world of the processes that
//! `mpiexec` or `srun` started.

use super::Comm;
use mpi::datatype::{Partition, PartitionMut};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Count;

/// MPI's world communicator; MPI is finalised when it drops.
pub struct MpiComm {
    // Dropped last (finalises MPI).
    world: SimpleCommunicator,
    _universe: mpi::environment::Universe,
}

impl MpiComm {
    /// Initialises MPI (once a process). Started without `mpiexec`, the process is a world
    /// of one.
    pub fn init() -> Option<Self> {
        // The run calls MPI from its thread pool's worker, one call at a time.
        let (universe, _) = mpi::initialize_with_threading(mpi::Threading::Serialized)?;
        let world = universe.world();
        Some(Self {
            world,
            _universe: universe,
        })
    }
}

impl std::fmt::Debug for MpiComm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "MpiComm(rank {} of {})", self.rank(), self.size())
    }
}

// SAFETY: MPI is initialised with MPI_THREAD_SERIALIZED and the run makes its calls from one
// thread at a time (the step loop's), never two at once.
unsafe impl Send for MpiComm {}
unsafe impl Sync for MpiComm {}

fn displacements(counts: &[Count]) -> Vec<Count> {
    counts
        .iter()
        .scan(0, |at, &c| {
            let d = *at;
            *at += c;
            Some(d)
        })
        .collect()
}

fn split(buf: Vec<u8>, counts: &[Count]) -> Vec<Vec<u8>> {
    let mut out = Vec::with_capacity(counts.len());
    let mut at = 0usize;
    for &c in counts {
        out.push(buf[at..at + c as usize].to_vec());
        at += c as usize;
    }
    out
}

impl Comm for MpiComm {
    fn rank(&self) -> usize {
        self.world.rank() as usize
    }

    fn size(&self) -> usize {
        self.world.size() as usize
    }

    fn all_gather(&self, mine: &[u8]) -> Vec<Vec<u8>> {
        let n = self.size();
        let count = mine.len() as Count;
        let mut counts = vec![0 as Count; n];
        self.world.all_gather_into(&count, &mut counts[..]);
        let displs = displacements(&counts);
        let total: usize = counts.iter().map(|&c| c as usize).sum();
        let mut buf = vec![0u8; total];
        {
            let mut part = PartitionMut::new(&mut buf[..], &counts[..], &displs[..]);
            self.world.all_gather_varcount_into(mine, &mut part);
        }
        split(buf, &counts)
    }

    fn all_gather_same(&self, mine: &[u8]) -> Vec<Vec<u8>> {
        let mut buf = vec![0u8; mine.len() * self.size()];
        self.world.all_gather_into(mine, &mut buf[..]);
        buf.chunks_exact(mine.len().max(1))
            .take(self.size())
            .map(<[u8]>::to_vec)
            .chain(std::iter::repeat_with(Vec::new))
            .take(self.size())
            .collect()
    }

    fn all_to_all_known(&self, outgoing: &[Vec<u8>], expected: &[usize]) -> Vec<Vec<u8>> {
        let n = self.size();
        assert!(outgoing.len() == n && expected.len() == n);
        let send_counts: Vec<Count> = outgoing.iter().map(|b| b.len() as Count).collect();
        let recv_counts: Vec<Count> = expected.iter().map(|&c| c as Count).collect();
        let send: Vec<u8> = outgoing.concat();
        let send_displs = displacements(&send_counts);
        let recv_displs = displacements(&recv_counts);
        let mut buf = vec![0u8; expected.iter().sum()];
        {
            let part = Partition::new(&send[..], &send_counts[..], &send_displs[..]);
            let mut recv = PartitionMut::new(&mut buf[..], &recv_counts[..], &recv_displs[..]);
            self.world.all_to_all_varcount_into(&part, &mut recv);
        }
        split(buf, &recv_counts)
    }

    fn all_to_all(&self, outgoing: &[Vec<u8>]) -> Vec<Vec<u8>> {
        let n = self.size();
        assert_eq!(outgoing.len(), n);
        let send_counts: Vec<Count> = outgoing.iter().map(|b| b.len() as Count).collect();
        let mut recv_counts = vec![0 as Count; n];
        self.world
            .all_to_all_into(&send_counts[..], &mut recv_counts[..]);
        let send: Vec<u8> = outgoing.concat();
        let send_displs = displacements(&send_counts);
        let recv_displs = displacements(&recv_counts);
        let total: usize = recv_counts.iter().map(|&c| c as usize).sum();
        let mut buf = vec![0u8; total];
        {
            let part = Partition::new(&send[..], &send_counts[..], &send_displs[..]);
            let mut recv = PartitionMut::new(&mut buf[..], &recv_counts[..], &recv_displs[..]);
            self.world.all_to_all_varcount_into(&part, &mut recv);
        }
        split(buf, &recv_counts)
    }

    fn abort(&self, code: i32) -> ! {
        self.world.abort(code)
    }
}
