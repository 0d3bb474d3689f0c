#!/usr/bin/env bash
# Builds the MPI binary of splashdown (feature `mpi`) into target/mpi/release/splashdown, for
# tests/mpi.rs and for running by hand:
#   tools/mpi/build.sh && mpiexec -n 2 target/mpi/release/splashdown run CASE --threads 1
# Installs Debian's MPICH and libclang (the `mpi` crate's build needs mpicc and libclang) if
# they are missing (needs root and apt-get). Its own target directory, so that the build of
# the tests (`cargo test --release`, no MPI) is not rebuilt with the feature and back.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
log() { echo "build.sh: $*" >&2; }

if ! command -v mpicc >/dev/null || ! command -v mpiexec >/dev/null || ! ls /usr/lib/llvm-*/lib/libclang*.so* >/dev/null 2>&1; then
    if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null; then
        log "MPI (mpicc, mpiexec) or libclang is missing and cannot be installed here (needs root and apt-get)"
        exit 2
    fi
    log "installing libclang-dev libmpich-dev mpich"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >&2 || true
    apt-get install -y -q --no-install-recommends libclang-dev libmpich-dev mpich >&2
fi
cd "$root"
cargo build --release --features mpi --bin splashdown --target-dir "$root/target/mpi" >&2
echo "$root/target/mpi/release/splashdown"
