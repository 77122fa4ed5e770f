#!/usr/bin/env bash
# The glTF export in real tools: the Khronos glTF validator (npm gltf-validator) finds no
# errors in exports of several kinds of solve, and headless Chromium (Debian's chromium,
# software WebGL) shows the exported Cornell box from its camera like the program's own
# display, without console errors. Needs node, viewer/node_modules (npm ci) and
# /usr/bin/chromium, which scripts/install-deps.sh installs; fails without them.
# Usage: viewer_test.sh WAVELUX
set -u
W="$1"
V="$(cd "$(dirname "$0")/../viewer" && pwd)"
S="$(cd "$(dirname "$0")/../scenes" && pwd)"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAILED: $*"; }
run() {  # description command...
    local what="$1"
    shift
    if "$@" >"$T/out" 2>&1; then ok; else bad "$what"; cat "$T/out"; fi
}

command -v node >/dev/null || { echo "FAILED: node is not installed (scripts/install-deps.sh)"; exit 1; }
[ -d "$V/node_modules/gltf-validator" ] || { echo "FAILED: $V/node_modules is missing (npm ci in viewer/)"; exit 1; }

# Exports of a diffuse solve, a glossy one (directional average), a polynomial basis (display
# sub-cells), a clustered scene (cluster boxes in the extras) and an MGF scene pass the validator.
run "solve cornell" "$W" solve --quiet --width 256 --height 256 --render display --spp 64 \
    --out "$T/cb.exr" --export-gltf "$T/cb.glb"
run "solve glossy" "$W" solve "$S/cornell_glossy.json" --quiet --width 32 --out "$T/g.exr" --export-gltf "$T/g.glb"
run "solve m2" "$W" solve --quiet --basis m2 --eps 1e-3 --width 32 --out "$T/m2.exr" --export-gltf "$T/m2.glb"
run "generate city" "$W" generate --kind city --polygons 2000 --seed 1 --out "$T/city.obj"
run "solve city" "$W" solve "$T/city.obj" --quiet --clustering oriented --width 32 --out "$T/city.exr" --export-gltf "$T/city.glb"
run "solve mgf" "$W" solve "$(dirname "$0")/data/mgf/cube.mgf" --quiet --width 32 --out "$T/mgf.exr" --export-gltf "$T/mgf.glb"
run "solve cornell, lightmaps from the elements" "$W" solve --quiet --width 256 --height 256 --render display --spp 64 \
    --out "$T/lm.exr" --export-gltf "$T/lm.glb" --export-gltf-lightmaps
run "solve glossy, lightmaps from the final gather" "$W" solve "$S/cornell_glossy.json" --quiet --width 32 \
    --lightmap-texels 65536 --out "$T/glm.exr" --export-gltf "$T/glm.glb" --export-gltf-lightmaps
[ -s "$T/lm.lightmap0.exr" ] && [ -s "$T/lm.lightmap0.png" ] && ok || bad "no lightmap page files beside lm.glb"
# The same solve as cb.glb, meshopt-compressed (the validator cannot decode EXT_meshopt_compression;
# the C++ tests decode it against the plain file, and the browser must show it like the display).
run "solve cornell, meshopt" "$W" solve --quiet --width 256 --height 256 --render display --spp 64 \
    --out "$T/mo.exr" --export-gltf "$T/mo.glb" --gltf-compression meshopt
[ "$(stat -c %s "$T/mo.glb")" -lt "$(stat -c %s "$T/cb.glb")" ] && ok || bad "mo.glb is not smaller than cb.glb"
for f in cb g m2 city mgf lm glm; do
    run "validator: $f.glb" node "$V/tests/validate.mjs" "$T/$f.glb"
done
node -e "const b=require('fs').readFileSync(process.argv[1]); const j=JSON.parse(b.subarray(20, 20 + b.readUInt32LE(12)).toString()); process.exit(j.scenes[0].extras.wavelux.clusters?.length > 0 ? 0 : 1)" "$T/city.glb" 2>/dev/null \
    && ok || bad "city.glb: no cluster boxes in the scene extras"

# The browser: the page loads, reports ready, logs no error; its picture of the Cornell box
# matches the display image (64 samples per pixel) after tone mapping. The display's own
# sampling noise is about 1% (16 against 256 samples per pixel); silhouettes are resolved with
# 16 samples per pixel in the browser, interiors are interpolated from the same vertex values.
# The same with the lightmapped export: the viewer samples the linear OpenEXR pages `wavelux
# view` copied (centroid-sampled, so silhouettes do not reach past a chart's gutter).
browser_matches() {  # glb display.png name
    run "chromium renders $3" node "$V/tests/browser_test.mjs" "$W" "$1" "$T/viewer-$3" "$T/shot-$3.png"
    cp "$T/out" "$T/browser-$3.log"
    if [ -s "$T/shot-$3.png" ]; then
        run "compare $3" "$W" compare "$T/shot-$3.png" "$2" --json "$T/cmp-$3.json" --quiet
        rel=$(node -e "console.log(JSON.parse(require('fs').readFileSync(process.argv[1])).overall.relative_rmse)" "$T/cmp-$3.json")
        echo "browser vs display ($3): relative RMSE $rel (after tone mapping)"
        node -e "process.exit(Number(process.argv[1]) < 0.03 ? 0 : 1)" "$rel" && ok || bad "browser vs display ($3): relative RMSE $rel >= 0.03"
    else
        bad "no screenshot of $3"
    fi
}
browser_matches "$T/cb.glb" "$T/cb.png" vertices
browser_matches "$T/lm.glb" "$T/lm.png" lightmaps
browser_matches "$T/mo.glb" "$T/mo.png" meshopt
grep -q '"hdrPages":1' "$T/browser-lightmaps.log" && ok || bad "the viewer did not load the OpenEXR lightmap"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
