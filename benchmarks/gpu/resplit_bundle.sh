#!/bin/bash
# The device tool carries at most 64 MiB a call, the working tree included (28 MiB since the shipped Go1 and
# AnymalTerrain policies), so ../shared/device/bundle.sh's two parts no longer fit beside it. Run this after
# bundle.sh (or on an already resplit bundle): it joins the bundle into one blob and cuts it into CHUNK_MB pieces,
# .dev1 ... .devN, one call each, in order, back to back (the machine is held only ~30 s between calls):
#   calls 1..N-1: "bash .devK/stage.sh"  carry [".devK"]
#   call N:       "bash .devN/stage.sh && export PYTHONPATH=/tmp/site:$PWD && ..."  carry [".devN"]
set -euo pipefail
cd "$(dirname "$0")/../.."
CHUNK_MB="${CHUNK_MB:-28}"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
if [ -f .dev1/chunk ]; then  # already resplit: join the chunks back
  for d in $(ls -d .dev* | sort -V); do cat "$d/chunk"; done > "$work/blob"
else
  [ -f .dev1/warpxz.00 ] && [ -f .dev2/site.tar.xz ] || { echo "run ../shared/device/bundle.sh first" >&2; exit 1; }
  cat .dev1/warpxz.00 $( [ -f .dev3/warpxz.00b ] && echo .dev3/warpxz.00b ) \
      $( [ -f .dev2/warpxz.01 ] && echo .dev2/warpxz.01 || echo .dev3/warpxz.01 ) > "$work/warp.so.xz"
  cp .dev2/site.tar.xz "$work/site.tar.xz"
  tar -C "$work" -cf "$work/blob" warp.so.xz site.tar.xz
fi
rm -rf .dev[0-9]*
split -b "${CHUNK_MB}M" -d -a 2 "$work/blob" "$work/part."
parts=("$work"/part.*); n=${#parts[@]}
for i in $(seq 1 "$n"); do
  mkdir -p ".dev$i" && mv "${parts[$((i - 1))]}" ".dev$i/chunk"
  if [ "$i" -lt "$n" ]; then
    printf '#!/bin/bash\n# Device call %d of %d: park this piece of the bundle on the GPU machine.\nmkdir -p /tmp/stage && cp .dev%d/chunk /tmp/stage/chunk.%02d && echo "stage %d done: make call %d now"\n' \
      "$i" "$n" "$i" "$i" "$i" "$((i + 1))" > ".dev$i/stage.sh"
  fi
done
cat > ".dev$n/stage.sh" <<S
#!/bin/bash
# Device call $n of $n: join the pieces into /tmp/site (skipped when already there).
set -e
if [ -f /tmp/site/.ok ]; then echo "bundle already staged in /tmp/site"; exit 0; fi
for i in \$(seq 1 $((n - 1))); do
  [ -f /tmp/stage/chunk.\$(printf %02d \$i) ] || { echo "fresh machine or lost piece: make calls 1-$((n - 1)) first (chunk \$i missing)" >&2; exit 3; }
done
cat /tmp/stage/chunk.* .dev$n/chunk | tar -C /tmp/stage -xf -
mkdir -p /tmp/site && xz -d -T0 -c /tmp/stage/site.tar.xz | tar -C /tmp/site -xf -
xz -d -T0 -c /tmp/stage/warp.so.xz > /tmp/site/warp/bin/warp.so
rm -f /tmp/stage/chunk.* && touch /tmp/site/.ok && echo "bundle staged in /tmp/site: export PYTHONPATH=/tmp/site:\\\$PWD"
S
du -sh .dev[0-9]*
