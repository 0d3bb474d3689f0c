#!/bin/bash
# One case as an MPI job: `sbatch --ntasks N tools/slurm/mpi_job.sh CASE OUT.mcap [run options]`
# runs `mpiexec -n $SLURM_NTASKS splashdown run CASE --out OUT.mcap` with
# $SLURM_CPUS_PER_TASK threads a rank (MPICH's mpiexec starts the ranks through Slurm;
# `srun --mpi=pmi2` works too where the MPI supports it). The binary is the MPI build,
# tools/mpi/build.sh, or $SPLASHDOWN_MPI_BIN; on a cluster, build it with the cluster's MPI.
#SBATCH --job-name=splashdown-mpi
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=1
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: sbatch [--ntasks N] $0 CASE OUT.mcap [run options]" >&2; exit 2; }
bin=${SPLASHDOWN_MPI_BIN:-$(dirname "$0")/../../target/mpi/release/splashdown}
case_file=$1
out=$2
shift 2
exec mpiexec -n "${SLURM_NTASKS:-1}" "$bin" run "$case_file" --out "$out" --threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
