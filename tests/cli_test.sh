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
expect_in "$T/err" "--basis: must be haar, f2, m2 or m3 (got 'm7')" "unknown basis message"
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
expect_in "$T/err" "--clustering: must be auto, none, isotropic or oriented" "unknown clustering message"
expect_exit 2 "density without clustering" "$W" solve --quiet --clustering none --render display --out "$T/scn.exr" --export-density "$T/scn.vdb"
expect_exit 2 "density not vdb" "$W" solve "$T/sc.json" --quiet --clustering oriented --out "$T/scy.exr" --export-density "$T/scy.png"
[ -e "$T/scn.vdb" ] || [ -e "$T/scy.exr" ] || [ -e "$T/scy.png" ] && bad "rejected clustered solve wrote output" || ok
expect_exit 2 "bad cluster visibility" "$W" solve --quiet --cluster-visibility fog --out "$T/scf.exr"
expect_in "$T/err" "--cluster-visibility: must be rays or volume" "bad cluster visibility message"
expect_exit 2 "negative memory budget" "$W" solve --quiet --memory-budget -1 --out "$T/scm.exr"
expect_in "$T/err" "memory-budget" "negative memory budget message"
expect_exit 2 "memory budget below the scene" "$W" solve --quiet --memory-budget 0.001 --out "$T/scb.exr"
expect_in "$T/err" "the solve needs .* before its links" "memory budget below the scene message"
expect_exit 2 "bench negative warmup" "$W" bench --suite clustering --warmup -1
expect_exit 2 "bench without its RenderPark scene" env WAVELUX_SHARED_DIR="$T/nowhere" "$W" bench --suite glossy --case cube-mgf-transports --warmup 0 --repeats 1
expect_in "$T/err" "nowhere/scenes/mgf/cube.mgf: file does not exist (set WAVELUX_SHARED_DIR" "bench without its RenderPark scene message"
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
expect_in "$T/err" "--width: must be an integer in 0 … 16384 (got -1)" "negative width message"
expect_exit 2 "importance single pass" "$W" solve --quiet --importance on --multigrid 1 --out "$T/imq.exr"
expect_exit 2 "bad importance" "$W" solve --quiet --importance maybe --out "$T/imb.exr"
expect_in "$T/gl.json" '"directions": "adaptive"' "adaptive directions by default"
expect_in "$T/gl.json" '"directional_cells"' "directional cells in the report"
expect_exit 0 "uniform directions" "$W" solve builtin:cornell-glossy --quiet --eps 1e-3 --width 32 --directions uniform --out "$T/glu.exr" --report "$T/glu.json"
expect_in "$T/glu.json" '"directions": "uniform"' "uniform directions in the report"
expect_exit 2 "bad directions" "$W" solve builtin:cornell-glossy --quiet --directions sparse --out "$T/gld.exr"
expect_in "$T/err" "--directions: must be adaptive or uniform (got 'sparse')" "bad directions message"
# The shipped glossy white furnace: L = L_e / (1 − 0.3 − 0.5) = 5 toward the camera on every
# wall, within 1% (measured 0.05%).
expect_exit 0 "glossy furnace" "$W" solve "$SRC/scenes/furnace_glossy.json" --quiet --out "$T/fu.exr" --report "$T/fu.json"
# The first channel after each "radiance_to_camera": [ line, all within 1% of 5.
if grep -A1 '"radiance_to_camera"' "$T/fu.json" | grep -v radiance_to_camera | grep -v -- '--' |
    awk '{v = $1 + 0; n++; if (v < 4.95 || v > 5.05) bad_value = 1} END {exit !(n == 6 && !bad_value)}'
then ok; else bad "glossy furnace: radiance toward the camera is not 5 within 1%"; fi
for f in glx glm glb gls glw imq imb gld; do [ -e "$T/$f.exr" ] && bad "rejected solve wrote $f.exr" || ok; done

# ---- Bad input never gets past the door: each class gives its exit code, one message naming
# the file and line, the JSON path or the flag, and writes nothing.
refused() {  # code description message-pattern command... (writes to $T/bad.exr)
    local code="$1" what="$2" pattern="$3"
    shift 3
    rm -f "$T/bad.exr" "$T/bad.png" "$T/bad.json"
    expect_exit "$code" "$what" "$@"
    expect_in "$T/err" "$pattern" "$what: message"
    [ "$(grep -c 'error' "$T/err")" -eq 1 ] && ok || bad "$what: not exactly one error line"
    for f in bad.exr bad.png bad.json; do [ -e "$T/$f" ] && bad "$what: wrote $f" || ok; done
}
quad='"surfaces": [{"name": "a", "quad": [[0,0,0], [1,0,0], [1,1,0], [0,1,0]], "material": "m"}]'
light='"m": {"diffuse": [0.5, 0.5, 0.5], "emission": [1, 1, 1]}'
out=(--quiet --out "$T/bad.exr" --report "$T/bad.json")
# Numbers past the range of a double, or of a setting.
printf '{"surfaces": [{"name": "a", "quad": [[1e400,0,0], [1,0,0], [1,1,0], [0,1,0]], "material": "m"}],\n "materials": {%s}}\n' "$light" >"$T/huge.json"
refused 2 "number past a double" "huge.json:1: number out of the range of a double: 1e400" "$W" solve "$T/huge.json" "${out[@]}"
printf '{"flatland": true, "materials": {%s},\n "segments": [{"from": [0, 0], "to": [1e400, 0], "material": "m"}]}\n' "$light" >"$T/hugeflat.json"
refused 2 "flatland number past a double" "hugeflat.json:2: number out of the range" "$W" flatland solve "$T/hugeflat.json" --quiet --report "$T/bad.json"
printf '{%s, "materials": {"m": {"diffuse": [0.5, 0.5, 0.5], "emission": [1, 1, 1], "phong": {"specular": [0.3, 0.3, 0.3], "exponent": 1e300}}}}\n' "$quad" >"$T/phong.json"
refused 2 "huge phong exponent" "phong.json: /materials/m: material 'm': phong exponent inf must be in" "$W" solve "$T/phong.json" "${out[@]}"
# Counts that would size an allocation are bounded first.
printf 'v a =\n\tp 0 0 0\nv b =\n\tp 1 0 0\nv c =\n\tp 1 1 0\nxf -a 100000 -t 1 0 0 -a 100000 -t 0 1 0\nf a b c\nxf\n' >"$T/arrays.mgf"
refused 2 "MGF arrays" "arrays.mgf:7: transform arrays would make 1e+10 copies" "$W" solve "$T/arrays.mgf" "${out[@]}"
printf '{"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],\n "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],\n "accessors": [{"componentType": 5126, "type": "VEC3", "count": 300000000}]}\n' >"$T/zeros.gltf"
refused 2 "glTF accessor count" "zeros.gltf: /accessors/0/count: 300000000 elements is more than" "$W" solve "$T/zeros.gltf" "${out[@]}"
refused 2 "image too large" "--width: must be an integer in 0 … 16384 (got 100000)" "$W" solve "${out[@]}" --width 100000 --height 100000
refused 2 "image pixels" "an image of 9000 × 9000 pixels is more than" "$W" solve "${out[@]}" --width 9000 --height 9000
# Empty or nonsense scenes are errors for every command that solves or renders.
: >"$T/empty.obj"
: >"$T/empty.mgf"
head -c 4096 /dev/urandom >"$T/random.obj"
printf '{}\n' >"$T/nothing.json"
printf '{"surfaces": [{"name": "flat", "triangle": [[0,0,0], [1,0,0], [2,0,0]], "material": "m"}],\n "materials": {%s}}\n' "$light" >"$T/degenerate.json"
mkdir -p "$T/folder"
for scene in empty.obj empty.mgf random.obj nothing.json degenerate.json; do
    refused 2 "no surface in $scene" "$scene: the scene has no surface" "$W" solve "$T/$scene" "${out[@]}"
done
refused 2 "no surface for reference" "empty.obj: the scene has no surface" "$W" reference "$T/empty.obj" --quiet --spp 1 --out "$T/bad.exr"
refused 2 "directory as scene" "folder: is a directory, not a scene file" "$W" solve "$T/folder" "${out[@]}"
printf '{"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "matrix": [1e308,0,0,0, 0,1e308,0,0, 0,0,1e308,0, 0,0,0,1]}],\n "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],\n "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],\n "bufferViews": [{"buffer": 0, "byteLength": 36}],\n "accessors": [{"bufferView": 0, "componentType": 5126, "type": "VEC3", "count": 3, "min": [0,0,0], "max": [1,1,0]}]}\n' >"$T/vast.gltf"
refused 2 "glTF area overflow" "vast.gltf" "$W" solve "$T/vast.gltf" "${out[@]}"
# Flags and the solver block are checked by one table, naming what the user typed.
refused 2 "eps inf" "--eps: expected a finite number (got 'inf')" "$W" solve "${out[@]}" --eps inf
refused 2 "negative threads" "--threads: must be an integer in 0 … 4096 (got -3)" "$W" solve "${out[@]}" --threads -3
refused 2 "zero spp" "--spp: must be an integer in 1 … 65536 (got 0)" "$W" solve "${out[@]}" --spp 0
refused 2 "negative spp" "--spp: must be an integer in 1 … 65536 (got -4)" "$W" solve "${out[@]}" --spp -4
refused 2 "negative max links" "--max-links: must be an integer in 0" "$W" solve "${out[@]}" --max-links -1
refused 2 "nan exposure" "--exposure: expected a finite number (got 'nan')" "$W" solve "${out[@]}" --exposure nan
refused 2 "negative seed" "--seed: must be an integer in 0 … 2⁶⁴ − 1 (got -1)" "$W" solve "${out[@]}" --seed -1
refused 2 "specular depth past 16" "--specular-depth: must be an integer in 0 … 16 (got 17)" "$W" solve "${out[@]}" --specular-depth 17
refused 2 "negative specular depth" "--specular-depth: must be an integer in 0 … 16 (got -1)" "$W" solve "${out[@]}" --specular-depth -1
printf 'm floor =\n\trd 0.3\n\trs 0.3 -0.1\nv a =\n\tp 0 0 0\nv b =\n\tp 1 0 0\nv c =\n\tp 1 1 0\nf a b c\n' >"$T/rough.mgf"
refused 2 "negative MGF roughness" "rough.mgf:3: 'rs' values must be non-negative" "$W" solve "$T/rough.mgf" "${out[@]}"
printf '{%s, "materials": {"m": {"diffuse": [0.5, 0.5, 0.5], "emission": [1, 1, 1], "ggx": {"reflectance": [0.5, 0.5, 0.5], "roughness": -0.2}}}}\n' "$quad" >"$T/ggxrough.json"
refused 2 "negative GGX roughness" "ggx roughness -0.2 must be in (0, 1]" "$W" solve "$T/ggxrough.json" "${out[@]}"
refused 2 "png as the image" "--out must name an OpenEXR .exr file" "$W" solve --quiet --out "$T/bad.png"
refused 2 "reference spp 0" "--spp: must be an integer in 1 … 65536 (got 0)" "$W" reference --spp 0 --out "$T/bad.exr"
printf '{%s, "materials": {%s}, "solver": {"eps": -1}}\n' "$quad" "$light" >"$T/eps.json"
refused 2 "solver block eps" "eps.json: /solver/eps: must be in (0, 10] (got -1)" "$W" solve "$T/eps.json" "${out[@]}"
printf '{%s, "materials": {%s}, "solver": {"max_links": -5}}\n' "$quad" "$light" >"$T/links.json"
refused 2 "solver block max links" "links.json: /solver/max_links: must be an integer in 0" "$W" solve "$T/links.json" "${out[@]}"
# Materials reflecting more than they receive.
printf '{%s, "materials": {"m": {"diffuse": [0.5, 0.5, 0.5], "emission": [1, 1, 1], "ggx": {"reflectance": [0.7, 0.7, 0.7], "roughness": 0.3}}}}\n' "$quad" >"$T/hot.json"
refused 2 "diffuse + GGX above 1" "hot.json: /materials/m: material 'm' reflects more light than it receives" "$W" solve "$T/hot.json" "${out[@]}"
printf '{%s, "materials": {"m": {"diffuse": [0.6, 0.6, 0.6], "emission": [1, 1, 1], "ward": {"specular": [0.5, 0.5, 0.5], "alpha": 0.2}}}}\n' "$quad" >"$T/ward.json"
refused 2 "diffuse + Ward above 1" "ward.json: /materials/m: material 'm' reflects more light than it receives" "$W" reference "$T/ward.json" --quiet --spp 1 --out "$T/bad.exr"
# All outputs or none: an unwritable report leaves no image, and names that are not UTF-8
# (a Latin-1 OBJ group) reach the report as valid UTF-8.
refused 3 "unwritable report" "/proc/r.json" "$W" solve --quiet --width 16 --out "$T/bad.exr" --report /proc/r.json
refused 3 "unwritable mesh" "/proc/m.ply" "$W" solve --quiet --width 16 --out "$T/bad.exr" --export-mesh /proc/m.ply
printf 'mtllib latin.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\ng caf\xe9\nusemtl lamp\nf 1 2 3\n' >"$T/latin.obj"
printf 'newmtl lamp\nKd 0.5 0.5 0.5\nKe 1 1 1\n' >"$T/latin.mtl"
expect_exit 0 "Latin-1 names" "$W" solve "$T/latin.obj" --quiet --width 16 --out "$T/latin.exr" --report "$T/latin.json"
python3 -c "import json, sys; json.load(open(sys.argv[1], encoding='utf-8'))" "$T/latin.json" && ok || bad "Latin-1 names: the report is not valid UTF-8 JSON"
# Unreadable inputs are bad input (2), not an output failure.
printf 'not an image' >"$T/junk.exr"
refused 2 "compare unreadable input" "junk.exr: cannot read EXR" "$W" compare "$T/junk.exr" "$T/latin.exr" --json "$T/bad.json"

# The glTF export and the viewer folder: bad outputs and bad inputs leave nothing behind.
refused 3 "unwritable glTF" "/proc/l.glb" "$W" solve --quiet --width 16 --out "$T/bad.exr" --export-gltf /proc/l.glb
refused 2 "glTF extension" "--export-gltf must name a .glb file" "$W" solve --quiet --width 16 --out "$T/bad.exr" --export-gltf "$T/lit.gltf"
expect_exit 0 "solve --export-gltf" "$W" solve --quiet --width 16 --out "$T/lit.exr" --export-gltf "$T/lit.glb"
[ -s "$T/lit.glb" ] && ok || bad "solve --export-gltf wrote no glb"
expect_exit 0 "view" "$W" view "$T/lit.glb" --quiet
for f in index.html viewer.js scene.glb three/three.module.js three/addons/loaders/GLTFLoader.js; do
    [ -s "$T/lit-viewer/$f" ] && ok || bad "view: no $f in the folder"
done
cmp -s "$T/lit.glb" "$T/lit-viewer/scene.glb" && ok || bad "view: scene.glb is not the input"
expect_exit 0 "view replaces its own folder" "$W" view "$T/lit.glb" --quiet --out "$T/lit-viewer"
mkdir -p "$T/mine" && touch "$T/mine/notes.txt"
refused 2 "view over a foreign folder" "is not a viewer folder" "$W" view "$T/lit.glb" --out "$T/mine"
[ -e "$T/mine/notes.txt" ] && [ ! -e "$T/mine/index.html" ] && ok || bad "view touched a foreign folder"
printf 'not a glb' >"$T/junk.glb"
refused 2 "view a non-glb" "junk.glb: not a binary glTF" "$W" view "$T/junk.glb"
[ ! -e "$T/junk-viewer" ] && ok || bad "view of a non-glb wrote a folder"
head -c 200 "$T/lit.glb" >"$T/cut.glb"
refused 2 "view a truncated glb" "cut.glb: the GLB header says" "$W" view "$T/cut.glb"
refused 2 "view a missing file" "nothere.glb: cannot open" "$W" view "$T/nothere.glb"
WAVELUX_VIEWER_DIR="$T/none" refused 2 "view without three.js" "run scripts/install-deps.sh" "$W" view "$T/lit.glb" --out "$T/v2"
[ ! -e "$T/v2" ] && ok || bad "view without three.js wrote a folder"
python3 - "$T" <<'PY'
import struct, sys
def glb(path, text, version=2):
    body = text.encode() + b' ' * (-len(text) % 4)
    data = b'glTF' + struct.pack('<II', version, 20 + len(body)) + struct.pack('<I', len(body)) + b'JSON' + body
    open(path, 'wb').write(data)
glb(sys.argv[1] + '/v1.glb', '{"asset": {"version": "1.0"}, "meshes": []}', version=1)
glb(sys.argv[1] + '/empty.glb', '{"asset": {"version": "2.0"}}')
glb(sys.argv[1] + '/badjson.glb', '{"asset": ')
PY
refused 2 "view a version-1 glb" "v1.glb: glTF container version 1" "$W" view "$T/v1.glb"
refused 2 "view a glb without meshes" "empty.glb: the glTF has no meshes" "$W" view "$T/empty.glb"
refused 2 "view a glb whose JSON is broken" "badjson.glb: the GLB's JSON chunk does not parse" "$W" view "$T/badjson.glb"
for f in v1 empty badjson; do [ ! -e "$T/$f-viewer" ] && ok || bad "view of $f.glb wrote a folder"; done
refused 2 "view --serve past 65535" "--serve takes a port number up to 65535" "$W" view "$T/lit.glb" --out "$T/v3" --serve 70000
[ ! -e "$T/v3" ] && ok || bad "view with a bad port wrote a folder"
refused 2 "compare PNGs with --layer" "--layer applies to OpenEXR files" "$W" compare "$T/lit.png" "$T/lit.png" --layer display
refused 2 "compare PNG with EXR" "not one of each" "$W" compare "$T/lit.png" "$T/lit.exr"
refused 2 "unknown glTF compression" "--gltf-compression" "$W" solve --quiet --width 16 --out "$T/bad.exr" --export-gltf "$T/c.glb" --gltf-compression zstd
refused 2 "lightmaps without glTF" "--export-gltf-lightmaps needs --export-gltf" "$W" solve --quiet --width 16 --out "$T/bad.exr" --export-gltf-lightmaps
"$W" generate --kind city --polygons 2000 --seed 1 --out "$T/city.obj" >/dev/null 2>&1
refused 2 "lightmap too small" "texels cannot hold" "$W" solve "$T/city.obj" --quiet --width 16 --out "$T/bad.exr" --export-gltf "$T/small.glb" --export-gltf-lightmaps --lightmap-texels 4096
[ ! -e "$T/small.glb" ] && [ ! -e "$T/small.lightmap0.exr" ] && ok || bad "a refused lightmap export left files"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
