#!/usr/bin/env bash
# Installs exactly the Debian 12 packages Talus needs; skips what is present (idempotent).
#   scripts/install-deps.sh            build + test dependencies
#   scripts/install-deps.sh --docs     also the plotting stack used by scripts/ (python3-matplotlib)
#   scripts/install-deps.sh --tests    also what the tests need beyond the build: Debian's VTK reader (python3-vtk9)
set -euo pipefail
pkgs=(
  cmake g++ make pkg-config
  libeigen3-dev                       # Eigen 3.4: small vectors, sparse matrices, CG + IC
  libboost-dev libboost-program-options-dev libboost-filesystem-dev   # Boost.DLL, Program_options
  libyaml-cpp-dev                     # scene input (line/column in error messages)
  nlohmann-json3-dev                  # summary.json
  libgtest-dev                        # GoogleTest
  libopenmpi-dev openmpi-bin          # Trilinos is built with MPI
  libtrilinos-teuchos-dev libtrilinos-kokkos-dev libtrilinos-kokkos-kernels-dev
  libtrilinos-tpetra-dev libtrilinos-belos-dev libtrilinos-ifpack2-dev
  libtrilinos-muelu-dev libtrilinos-xpetra-dev   # MueLu: algebraic multigrid preconditioner of the belos plug-in;
  libtrilinos-thyra-dev libtrilinos-rtop-dev libtrilinos-epetra-dev libtrilinos-epetraext-dev   # headers MueLu's include
  libtrilinos-zoltan2-dev libtrilinos-zoltan-dev libptscotch-dev   # distributed runs: Zoltan2 partitioner (its headers
                                                                   # include zoltan_types.h and ptscotch.h)
)
for arg in "$@"; do
  case "$arg" in
    --docs) pkgs+=(python3-matplotlib python3-numpy) ;;
    --tests) pkgs+=(python3-vtk9) ;;
    *) echo "install-deps: unknown option $arg (--docs, --tests)" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]}"
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO=sudo
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all ${#pkgs[@]} packages present"
fi
