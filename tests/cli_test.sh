#!/usr/bin/env bash
# End-to-end checks of the wavelux program: the main job on the built-in scene, and bad input
# giving one located message, exit code 2 and no output files. Usage: cli_test.sh WAVELUX
set -u
W="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAILED: $*"; }

expect_exit() {  # expected-code description command...
    local want="$1" what="$2"
    shift 2
    "$@" >"$T/out" 2>"$T/err"
    local got=$?
    if [ "$got" -eq "$want" ]; then ok; else bad "$what: exit $got, wanted $want"; cat "$T/err"; fi
}
expect_in() {  # file pattern description
    if grep -q -- "$2" "$1"; then ok; else bad "$3: '$2' not in output"; cat "$1"; fi
}

# The main job: solve the built-in Cornell box, image + preview + report + mesh.
expect_exit 0 "solve builtin" "$W" solve --quiet --out "$T/cb.exr" --report "$T/cb.json" --export-mesh "$T/cb.ply"
for f in cb.exr cb.png cb.json cb.ply; do [ -s "$T/$f" ] && ok || bad "solve did not write $f"; done
expect_in "$T/cb.json" '"converged": true' "report"
expect_in "$T/cb.json" '"surfaces"' "report surfaces"
ls "$T" | grep -q tmp && bad "temporary files left behind" || ok

# The shipped JSON scene (OBJ + MTL include, camera, solver block) solves too.
SRC="$(cd "$(dirname "$0")/.." && pwd)"
expect_exit 0 "solve shipped scene" "$W" solve "$SRC/scenes/cornell_box.json" --quiet --render display --out "$T/shipped.exr" --report "$T/shipped.json"
expect_in "$T/shipped.json" '"converged": true' "shipped scene report"

# A wavelet basis end to end (coarse ε keeps it quick), and a bad basis name.
expect_exit 0 "solve m2" "$W" solve --quiet --basis m2 --eps 1e-4 --render display --out "$T/m2.exr" --report "$T/m2.json" --export-mesh "$T/m2.ply"
expect_in "$T/m2.json" '"basis": "m2"' "m2 report basis"
expect_in "$T/m2.json" '"oracle": "interpolation"' "m2 default oracle"
expect_exit 2 "unknown basis" "$W" solve --quiet --basis m7 --out "$T/m7.exr"
expect_in "$T/err" "unknown basis 'm7'" "unknown basis message"
[ -e "$T/m7.exr" ] && bad "unknown basis wrote an image" || ok
# Flatland: a seed figure and a small sparsity table.
expect_exit 0 "flatland matrix" "$W" flatland matrix --config perpendicular --n 16 --basis m2 --realization nonstandard --out "$T/fl.png"
[ -s "$T/fl.png" ] && ok || bad "flatland matrix did not write the PNG"
expect_exit 2 "flatland matrix bad n" "$W" flatland matrix --config parallel --n 12 --out "$T/fl12.png"

# Large-scene generator: reproducible, loadable, about the asked size.
expect_exit 0 "generate city" "$W" generate --kind city --polygons 2000 --seed 3 --out "$T/city.obj" --quiet
expect_exit 0 "info generated" "$W" info "$T/city.json" --json
expect_in "$T/out" '"emitters": 1' "generated scene has its sky"
mkdir -p "$T/again"
expect_exit 0 "generate again" "$W" generate --kind city --polygons 2000 --seed 3 --out "$T/again/city.obj" --quiet
cmp -s "$T/city.obj" "$T/again/city.obj" && ok || bad "generate is not reproducible"
expect_exit 2 "generate bad kind" "$W" generate --kind moon --polygons 2000 --out "$T/moon.obj"
expect_exit 2 "generate too few polygons" "$W" generate --kind city --polygons 10 --out "$T/few.obj"
expect_exit 2 "generate non-obj output" "$W" generate --kind city --polygons 2000 --out "$T/city.ply"
[ -e "$T/few.obj" ] || [ -e "$T/city.ply" ] && bad "rejected generate wrote a file" || ok

# info on the built-in scene and on an OBJ + MTL.
expect_exit 0 "info builtin" "$W" info
expect_in "$T/out" "16 quads" "info builtin"
cat >"$T/room.mtl" <<'MTL'
newmtl white
Kd 0.7 0.7 0.7
newmtl lamp
Ke 5 5 5
MTL
cat >"$T/room.obj" <<'OBJ'
mtllib room.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
o floor
usemtl white
f 1 2 3 4
o lamp
usemtl lamp
f 5 6 7
OBJ
expect_exit 0 "info obj" "$W" info "$T/room.obj" --json
expect_in "$T/out" '"surfaces": 2' "info obj json"
expect_in "$T/out" '"emitters": 1' "info obj json"

# convert writes OBJ + MTL that load back.
expect_exit 0 "convert builtin" "$W" convert builtin:cornell --out "$T/conv.obj" --quiet
expect_exit 0 "info converted" "$W" info "$T/conv.obj"
expect_in "$T/out" "16 quads" "converted scene"
expect_exit 2 "convert to a non-obj" "$W" convert builtin:cornell --out "$T/conv.ply"

# Bad input: exit 2, message with file and line, no output written.
printf 'v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n' >"$T/nan.obj"
expect_exit 2 "NaN vertex" "$W" solve "$T/nan.obj" --quiet --out "$T/nan.exr" --report "$T/nan.json"
expect_in "$T/err" "nan.obj:2" "NaN vertex location"
[ -e "$T/nan.exr" ] || [ -e "$T/nan.json" ] && bad "output written for bad input" || ok
printf '{"materials": {"w": {"difuse": 0.5}}}\n' >"$T/typo.json"
expect_exit 2 "unknown key" "$W" info "$T/typo.json"
expect_in "$T/err" "/materials/w/difuse" "unknown key path"
printf '{"solver": {"epsilon": 0.1}}\n' >"$T/solver.json"
expect_exit 2 "unknown solver key" "$W" solve "$T/solver.json" --quiet --out "$T/s.exr"
expect_in "$T/err" "/solver/epsilon" "unknown solver key path"
[ -e "$T/s.exr" ] && bad "output written for a bad solver block" || ok
expect_exit 2 "unknown option" "$W" solve --no-such-flag
expect_exit 2 "bad solver name" "$W" solve --solver nope --quiet --out "$T/x.exr"
expect_exit 3 "missing output directory" "$W" solve --quiet --out "$T/nodir/x.exr"
expect_exit 2 "missing file" "$W" info "$T/does-not-exist.obj"

# Flatland: the shipped segment scenes solve; bad segment scenes give exit 2 and no report.
expect_exit 0 "flatland solve box" "$W" flatland solve "$SRC/scenes/flatland_box.json" --basis m2 --quiet --report "$T/fbox.json"
expect_in "$T/fbox.json" '"converged": true' "flatland report"
expect_in "$T/fbox.json" '"segments"' "flatland report segments"
expect_exit 0 "flatland solve parallel" "$W" flatland solve "$SRC/scenes/flatland_parallel.json"
expect_in "$T/out" "receiver" "flatland table"
expect_exit 0 "info flatland" "$W" info "$SRC/scenes/flatland_box.json"
expect_in "$T/out" "9 flatland segments" "info flatland"
printf '{"flatland": true, "materials": {"w": {"diffuse": 0.5}},\n "segments": [{"from": [0, 0], "to": [1], "material": "w"}]}\n' >"$T/fbad.json"
expect_exit 2 "flatland bad point" "$W" flatland solve "$T/fbad.json" --quiet --report "$T/fbad_report.json"
expect_in "$T/err" "/segments/0/to" "flatland error path"
[ -e "$T/fbad_report.json" ] && bad "report written for a bad flatland scene" || ok
expect_exit 2 "flatland solve of a 3D scene" "$W" flatland solve "$SRC/scenes/cornell_box.json" --quiet
expect_exit 2 "solve of a flatland scene" "$W" solve "$SRC/scenes/flatland_box.json" --quiet --out "$T/f.exr"
[ -e "$T/f.exr" ] && bad "image written for a flatland scene" || ok

# Clustering study: a tiny city at one coarse ε, three modes against a fine reference; bad input
# (an ε list with a typo, a report of another scene) exits 2 and writes nothing.
expect_exit 0 "generate study city" "$W" generate --kind city --polygons 600 --seed 2 --out "$T/sc.obj" --quiet
expect_exit 0 "study clustering" "$W" study clustering "$T/sc.json" --eps 1e-3 --out "$T/study" -q
for f in clustering_study.md clustering_study.json error_vs_time.png links_vs_eps.png; do
    [ -s "$T/study/$f" ] && ok || bad "study clustering did not write $f"
done
for m in none isotropic oriented; do expect_in "$T/study/clustering_study.json" "\"mode\": \"$m\"" "study mode $m"; done
expect_in "$T/study/clustering_study.md" "fine unclustered solve" "study names its reference"
expect_exit 2 "study bad eps" "$W" study clustering "$T/sc.json" --eps 1e-3,x --out "$T/study_bad" -q
expect_in "$T/err" "--eps" "study bad eps message"
expect_exit 2 "study mismatched reference" "$W" study clustering "$T/sc.json" --eps 1e-3 --reference "$T/cb.json" --out "$T/study_bad" -q
expect_in "$T/err" "different scene" "study mismatched reference message"
[ -e "$T/study_bad" ] && bad "rejected study wrote output" || ok

# Clustered solves of the study city: oriented with rays, isotropic with volume visibility and
# the density grid exported; bad clustering requests exit 2 before any output.
expect_exit 0 "solve clustered" "$W" solve "$T/sc.json" --quiet --eps 1e-3 --clustering oriented --render display --out "$T/scl.exr" --report "$T/scl.json"
expect_in "$T/scl.json" '"transfer": "oriented"' "clustered report"
expect_in "$T/scl.json" '"octree_depth"' "clustered report octree"
expect_exit 0 "solve clustered volume" "$W" solve "$T/sc.json" --quiet --eps 1e-3 --clustering isotropic --cluster-visibility volume --render display --out "$T/scv.exr" --export-density "$T/scv.vdb"
[ -s "$T/scv.vdb" ] && ok || bad "density grid not written"
expect_exit 2 "unknown clustering" "$W" solve "$T/sc.json" --quiet --clustering anisotropic --out "$T/scx.exr"
expect_in "$T/err" "unknown cluster transfer" "unknown clustering message"
expect_exit 2 "density without clustering" "$W" solve --quiet --clustering none --render display --out "$T/scn.exr" --export-density "$T/scn.vdb"
expect_exit 2 "density not vdb" "$W" solve "$T/sc.json" --quiet --clustering oriented --out "$T/scy.exr" --export-density "$T/scy.png"
[ -e "$T/scn.vdb" ] || [ -e "$T/scy.exr" ] || [ -e "$T/scy.png" ] && bad "rejected clustered solve wrote output" || ok
expect_exit 2 "bad cluster visibility" "$W" solve --quiet --cluster-visibility fog --out "$T/scf.exr"
expect_in "$T/err" "unknown cluster visibility" "bad cluster visibility message"
expect_exit 2 "negative memory budget" "$W" solve --quiet --memory-budget -1 --out "$T/scm.exr"
expect_in "$T/err" "memory-budget" "negative memory budget message"
expect_exit 2 "memory budget below the scene" "$W" solve --quiet --memory-budget 0.001 --out "$T/scb.exr"
expect_in "$T/err" "below what the solve already holds" "memory budget below the scene message"
expect_exit 2 "bench negative warmup" "$W" bench --suite clustering --warmup -1
[ -e "$T/scf.exr" ] || [ -e "$T/scm.exr" ] || [ -e "$T/scb.exr" ] && bad "rejected solve wrote an image" || ok
expect_exit 2 "southwell with clusters" "$W" solve "$T/sc.json" --quiet --clustering oriented --solver southwell --out "$T/scs.exr"


# Glossy radiance: the built-in glossy box and the shipped glossy scenes solve with the radiance
# transport; a view-dependent solve; refused combinations exit 2 before any output.
expect_exit 0 "solve builtin glossy" "$W" solve builtin:cornell-glossy --quiet --eps 1e-3 --width 48 --out "$T/gl.exr" --report "$T/gl.json"
expect_in "$T/gl.json" '"transport": "radiance"' "glossy report transport"
expect_in "$T/gl.json" '"radiance_to_camera"' "glossy report radiance toward the camera"
expect_in "$T/gl.json" '"converged": true' "glossy solve converged"
expect_exit 0 "solve shipped ggx" "$W" solve "$SRC/scenes/cornell_ggx.json" --quiet --eps 1e-3 --width 32 --out "$T/ggx.exr" --report "$T/ggx.json"
expect_in "$T/ggx.json" '"glossy_surfaces": 10' "ggx scene has ten glossy faces"
expect_exit 0 "solve shipped glossy" "$W" solve "$SRC/scenes/cornell_glossy.json" --quiet --eps 1e-3 --width 32 --render display --out "$T/glj.exr"
expect_exit 0 "glossy as radiosity" "$W" solve builtin:cornell-glossy --quiet --eps 1e-3 --transport radiosity --width 32 --out "$T/glr.exr" --report "$T/glr.json"
expect_in "$T/glr.json" '"transport": "radiosity"' "radiosity transport on request"
expect_exit 0 "importance on" "$W" solve --quiet --eps 1e-3 --importance on --render display --width 32 --out "$T/imp.exr" --report "$T/imp.json"
expect_in "$T/imp.json" '"importance": "on"' "importance in the report"
expect_exit 2 "radiance without glossy" "$W" solve --quiet --transport radiance --out "$T/glx.exr"
expect_in "$T/err" "no glossy material" "radiance without glossy message"
expect_exit 0 "radiance with clusters" "$W" solve builtin:cornell-glossy --quiet --eps 1e-3 --width 32 --transport radiance --clustering oriented --out "$T/glc.exr" --report "$T/glc.json"
expect_in "$T/glc.json" "\"transport\": \"radiance\"" "radiance with clusters in the report"
expect_in "$T/glc.json" "\"cluster_tables\": 1" "glossy cluster tables in the report"
expect_exit 2 "radiance with m2" "$W" solve builtin:cornell-glossy --quiet --transport radiance --basis m2 --out "$T/glm.exr"
expect_exit 2 "bad transport" "$W" solve --quiet --transport photons --out "$T/glb.exr"
expect_exit 2 "radiance with southwell" "$W" solve builtin:cornell-glossy --quiet --transport radiance --solver southwell --clustering none --out "$T/gls.exr"
expect_exit 2 "negative width" "$W" solve --quiet --width -1 --out "$T/glw.exr"
expect_in "$T/err" "--width and --height must be positive" "negative width message"
expect_exit 2 "importance single pass" "$W" solve --quiet --importance on --multigrid 1 --out "$T/imq.exr"
expect_exit 2 "bad importance" "$W" solve --quiet --importance maybe --out "$T/imb.exr"
expect_in "$T/gl.json" '"directions": "adaptive"' "adaptive directions by default"
expect_in "$T/gl.json" '"directional_cells"' "directional cells in the report"
expect_exit 0 "uniform directions" "$W" solve builtin:cornell-glossy --quiet --eps 1e-3 --width 32 --directions uniform --out "$T/glu.exr" --report "$T/glu.json"
expect_in "$T/glu.json" '"directions": "uniform"' "uniform directions in the report"
expect_exit 2 "bad directions" "$W" solve builtin:cornell-glossy --quiet --directions sparse --out "$T/gld.exr"
expect_in "$T/err" "--directions must be adaptive or uniform" "bad directions message"
# The shipped glossy white furnace: L = L_e / (1 − 0.3 − 0.5) = 5 toward the camera on every
# wall, within 1% (measured 0.05%).
expect_exit 0 "glossy furnace" "$W" solve "$SRC/scenes/furnace_glossy.json" --quiet --out "$T/fu.exr" --report "$T/fu.json"
# The first channel after each "radiance_to_camera": [ line, all within 1% of 5.
if grep -A1 '"radiance_to_camera"' "$T/fu.json" | grep -v radiance_to_camera | grep -v -- '--' |
    awk '{v = $1 + 0; n++; if (v < 4.95 || v > 5.05) bad_value = 1} END {exit !(n == 6 && !bad_value)}'
then ok; else bad "glossy furnace: radiance toward the camera is not 5 within 1%"; fi
for f in glx glm glb gls glw imq imb gld; do [ -e "$T/$f.exr" ] && bad "rejected solve wrote $f.exr" || ok; done

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
