#!/bin/sh
# Install the Debian packages ellipflow needs, if any are missing.
# Run as root it calls apt-get; otherwise it prints the exact command to run.
# Usage: scripts/deps.sh [build|plot|cfd|fuzz|bench|all]   (default: build)
set -eu

build="gcc make pkg-config libsundials-dev libgsl-dev libinih-dev libcmocka-dev time"
# camera films: frames (libpng, libtiff), videos (FFmpeg's libraries; the
# ffmpeg program lets the tests and users turn frames into a video)
build="$build libpng-dev libtiff-dev libavformat-dev libavcodec-dev libavutil-dev libswscale-dev ffmpeg"
# large runs: frames in HDF5 (format = hdf5); h5dump lets the tests read them independently
build="$build libhdf5-dev hdf5-tools"
# the kinetic model's interaction term: FFTs over x, y (FFTW)
build="$build libfftw3-dev"
# the kinetic steady state's sparse LU (UMFPACK, with METIS's ordering)
build="$build libsuitesparse-dev"
# and its dense kernels' BLAS: OpenBLAS (Debian's OpenMP build); the
# channel's LU at 0.25 cm, 36 angles took 2.3 s with it, 5.1 s with the
# reference BLAS
build="$build libopenblas0-openmp"
# fits over MPI ranks (make mpi: bin/ellipflow-mpi) and their tests
build="$build libopenmpi-dev openmpi-bin"
plot="gnuplot-nox"
cfd="openfoam"
fuzz="clang libclang-rt-dev libomp-dev"   # make fuzz: libFuzzer with ASan and UBSan, LLVM OpenMP
bench="lammps"   # make bench: LAMMPS's Gay-Berne ellipses beside ellipflow (bench/lammps.sh)

case "${1:-build}" in
  build) want="$build" ;;
  plot)  want="$plot" ;;
  cfd)   want="$cfd" ;;
  fuzz)  want="$fuzz" ;;
  bench) want="$bench" ;;
  all)   want="$build $plot" ;;
  *) echo "scripts/deps.sh: unknown set '$1' (expected build, plot, cfd, fuzz, bench or all)" >&2; exit 2 ;;
esac

missing=""
for p in $want; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -z "$missing" ]; then echo "scripts/deps.sh: the Debian packages are installed:" $want; exit 0; fi

if [ "$(id -u)" -ne 0 ]; then
  echo "ellipflow needs these Debian packages:$missing" >&2
  echo "install them with:  sudo apt-get install -y$missing" >&2
  exit 1
fi
echo "installing Debian packages:$missing"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
# shellcheck disable=SC2086
apt-get install -y -qq --no-install-recommends $missing >/dev/null
