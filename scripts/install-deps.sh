#!/usr/bin/env bash
# Installs every Debian 12 package that sqgrasp's build and tests use.
# Non-interactive and idempotent: when everything is already installed it
# returns at once, without touching the network.
#
#   scripts/install-deps.sh          install what is missing
#   scripts/install-deps.sh --check  exit 0 when nothing is missing, 1 otherwise
set -euo pipefail

readonly PACKAGES=(
  build-essential
  cmake
  pkg-config
  git
  # scripts/check_layers.py (the layering test) and the fuzz seed writer.
  python3
  libeigen3-dev
  libpcl-dev
  nlohmann-json3-dev
  libcli11-dev
  libgtest-dev
  libgmock-dev
  libbenchmark-dev
  libceres-dev
  libtbb-dev
  # grasp/: GJK/MPR for the exact gripper-superquadric collision test.
  libccd-dev
  # sim/: Embree 3 (depth views), MuJoCo 2.2.2, TinyXML (object.urdf; also
  # pulled in by liburdfdom-dev), qhull (merging convex parts; also pulled in
  # by libmujoco-dev), gnuplot (the success plot).
  libembree-dev
  libmujoco-dev
  libtinyxml-dev
  libqhull-dev
  gnuplot-nox
  libpng-dev
  libyaml-cpp-dev
  libhdf5-dev
  liburdfdom-dev
  liborocos-kdl-dev
  libjs-three
  chromium
  clang-format
  # python/: the Python module (pybind11, numpy), its tests (pytest), the
  # Open3D interop and the Dask sweep example.
  pybind11-dev
  python3-dev
  python3-numpy
  python3-pytest
  python3-open3d
  python3-distributed
  # scripts/fuzz.sh: libFuzzer, ASan and UBSan come with clang's runtime.
  clang-14
  libclang-rt-14-dev
)

# Prints the packages of PACKAGES that are not fully installed.
missing_packages() {
  local pkg status
  for pkg in "${PACKAGES[@]}"; do
    status=$(dpkg-query -W -f='${db:Status-Status}' "${pkg}" 2>/dev/null || true)
    if [[ "${status}" != "installed" ]]; then
      echo "${pkg}"
    fi
  done
}

if ! command -v dpkg-query >/dev/null 2>&1 || ! command -v apt-get >/dev/null 2>&1; then
  echo "install-deps.sh: dpkg-query/apt-get not found; this script needs Debian 12 (bookworm)." \
       "Install the packages listed in ${0} by other means." >&2
  exit 1
fi

mapfile -t missing < <(missing_packages)

if [[ "${1:-}" == "--check" ]]; then
  if (( ${#missing[@]} == 0 )); then
    exit 0
  fi
  echo "install-deps.sh: missing packages: ${missing[*]}" >&2
  exit 1
fi

if (( ${#missing[@]} == 0 )); then
  echo "install-deps.sh: all ${#PACKAGES[@]} packages are already installed." >&2
  exit 0
fi

SUDO=()
if [[ "$(id -u)" -ne 0 ]]; then
  if ! command -v sudo >/dev/null 2>&1; then
    echo "install-deps.sh: missing packages: ${missing[*]}; not running as root and sudo is" \
         "not available. Run this script as root, or install them with" \
         "'apt-get install ${missing[*]}'." >&2
    exit 1
  fi
  SUDO=(sudo)
fi

echo "install-deps.sh: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" apt-get update
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get install -y --no-install-recommends "${PACKAGES[@]}"

mapfile -t still_missing < <(missing_packages)
if (( ${#still_missing[@]} != 0 )); then
  echo "install-deps.sh: apt-get finished but these packages are still not installed:" \
       "${still_missing[*]}; check the apt output above." >&2
  exit 1
fi
echo "install-deps.sh: done." >&2
