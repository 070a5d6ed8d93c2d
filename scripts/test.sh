#!/usr/bin/env bash
# The README's test command: install what is missing, build, run every test (unit, integration, validation), then
# install Talus into a prefix and build + test the out-of-tree example plug-in against it, as a researcher would.
set -euo pipefail  # pipefail: a failing ctest fails the script even through tee
cd "$(dirname "$0")/.."
root=$PWD
build=${TALUS_BUILD_DIR:-build}
start=$(date +%s)
bash scripts/install-deps.sh --tests
bash scripts/build.sh
# Tests run two at a time, one OpenMP thread each (two cores).
log=$(mktemp)
(cd "$build" && OMP_NUM_THREADS=1 ctest -j2 --output-on-failure --timeout 900) | tee "$log"
main_total=$(grep -Eo 'tests failed out of [0-9]+' "$log" | grep -Eo '[0-9]+$' || echo 0)

prefix="$root/$build/install"
cmake --install "$build" --prefix "$prefix" >/dev/null
oot="$root/$build/custom_plugin"
cmake -S examples/custom_plugin -B "$oot" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$oot" -j"$(nproc)"
(cd "$oot" && OMP_NUM_THREADS=1 ctest --output-on-failure) | tee "$log"
oot_total=$(grep -Eo 'tests failed out of [0-9]+' "$log" | grep -Eo '[0-9]+$' || echo 0)
rm -f "$log"
so=$(find "$oot" -name 'bingham.so' | head -n 1)
# the listing is read whole first: grep -q would stop reading at the match and fail the pipe (pipefail)
listed=$(TALUS_PLUGIN_PATH="$(dirname "$so")" "$prefix/bin/talus" list)
grep -q "bingham" <<< "$listed" || { echo "out-of-tree plug-in not listed by the installed talus" >&2; exit 1; }
# The out-of-tree rheology unchanged under MPI: a Bingham dam break on one process and over two (mpiexec), the same
# front to 0.5% and the same particles (README "Writing a plug-in"; docs/distributed.md).
oot_scene="$oot/bingham_dam_break.yaml"
cat > "$oot_scene" <<YAML
plugins: [$so]
scene: {type: dam_break, width: 0.146, resolution: 16, tank_length: 5, end_time_normalised: 1.5}
rheology: {type: bingham, yield_stress: 5.0, plastic_viscosity: 0.1, regularisation: 100.0}
boundary: {type: dummy_particles, layers: 3, slip: free_slip}
free_surface: {type: free_surface_density, beta: 0.9}
pressure_solver: {type: belos}
output: {vtk: false}
YAML
OMP_NUM_THREADS=1 "$prefix/bin/talus" run "$oot_scene" -o "$oot/bingham_1" --overwrite --quiet
OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1 \
  mpiexec -n 2 --oversubscribe "$prefix/bin/talus" run "$oot_scene" -o "$oot/bingham_2" --overwrite --quiet
python3 - "$oot/bingham_1" "$oot/bingham_2" <<'PY'
import csv, json, sys
one, two = (json.load(open(d + "/summary.json")) for d in sys.argv[1:])
front = [float(list(csv.DictReader(open(d + "/diagnostics.csv")))[-1]["front_normalised"]) for d in sys.argv[1:]]
assert two["distribution"]["processes"] == 2 and two["modules"]["rheology"]["name"] == "bingham", two["modules"]
assert one["particles"] == two["particles"], (one["particles"], two["particles"])
assert abs(front[1] - front[0]) <= 0.005 * front[0], front
print(f"out-of-tree bingham over 2 MPI processes: front {front[1]:.4f} against {front[0]:.4f} on one")
PY
oot_total=$((oot_total + 1))
echo "test.sh: $main_total framework tests and $oot_total out-of-tree plug-in tests, in $(( $(date +%s) - start )) s"
echo "$(( main_total + oot_total )) passed, 0 failed"
