#!/usr/bin/env bash
# localize_refusals.sh <trafficloc> <scratch dir> <map> <image>: images too small for the network
# are refused with a message (with the focal estimated, a 1x1 image gave a pose with a 0 px focal
# and a 16x9 one a camera kilometres outside the map, both with exit 0); a truncated PNG gives
# one line, without libpng's own.
set -u
cli="$1"; t="$2"; map="$3"; image="$4"
rm -rf "$t"; mkdir -p "$t"
fail() { echo "FAIL: $*"; exit 1; }
base64 -d >"$t/one_pixel.png" <<<"iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGNgYGgAAACEAIHJde6SAAAAAElFTkSuQmCC"
base64 -d >"$t/sixteen_by_nine.png" <<<"iVBORw0KGgoAAAANSUhEUgAAABAAAAAJCAIAAAC0SDtlAAABAUlEQVR4nA3LIQFEIRBAwY1AAAQRkMgfAUEAImyEFwBBBCSSCAgCEGEjEOFu/IgITghCFD4hC1VQAaELQ1jCFq5gwhNEPM4TPNHzebKnetSDp3uGZ3m253rM8/w/JFwiJGLiS+RETWiCRE+MxErsxE1Y4qV/KLhCKMTCV8iFWtAChV4YhVXYhVuwwiv/oDglKFH5lKxURRWUrgxlKVu5iilP/6HhGqERG18jN2pDGzR6YzRWYzduwxqv/cPETcIkTr5JntSJTpj0yZisyZ7ciU3e/IeDO4RDPHyHfKgHPXDoh3FYh324Bzu88w+GM4IRjc/IRjXUwOjGMJaxjWuY8YwfGqHKgbfnyYEAAAAASUVORK5CYII="
for small in one_pixel sixteen_by_nine; do
  for focal in "" "--hfov 90"; do
    "$cli" localize --map "$map" --image "$t/$small.png" $focal --threads 1 >"$t/out" 2>"$t/err"; code=$?
    echo "$small $focal: exit $code: $(cat "$t/err")"
    [[ $code -ne 0 && $code -lt 128 ]] || fail "$small.png $focal: expected a non-zero exit without a crash"
    grep -q "the network needs at least" "$t/err" || fail "$small.png: the message does not say the image is too small"
    [[ $(wc -l <"$t/err") -eq 1 ]] || fail "$small.png: more than one line on stderr (library warnings?)"
  done
done
head -c 3000 "$image" >"$t/truncated.png"
"$cli" localize --map "$map" --image "$t/truncated.png" --hfov 90 --threads 1 >"$t/out" 2>"$t/err"; code=$?
echo "truncated: exit $code: $(cat "$t/err")"
[[ $code -ne 0 && $code -lt 128 ]] || fail "truncated.png: expected a non-zero exit without a crash"
[[ "$(cat "$t/err")" == *"cannot read image"* && $(wc -l <"$t/err") -eq 1 ]] || fail "truncated.png: not one line"
rm -rf "$t"
echo ok
