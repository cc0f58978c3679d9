#!/bin/bash
# The device tool carries at most 64 MiB a call, the working tree included (12 MB since the Franka and ANYmal assets):
# ../shared/device/bundle.sh's .dev1 (58 MiB of warp's library) no longer fits beside it. Run this after bundle.sh:
# it moves the tail of .dev1's part and .dev2's part of warp's library into .dev3, so that three calls stage it:
#   call 1: "bash .dev1/stage.sh"  carry [".dev1"]     call 2: "bash .dev3/stage.sh"  carry [".dev3"]
#   call 3: "bash .dev2/stage.sh && export PYTHONPATH=/tmp/site:$PWD && ..."  carry [".dev2"]
set -euo pipefail
cd "$(dirname "$0")/../.."
[ -f .dev1/warpxz.00 ] && [ -f .dev2/warpxz.01 ] || { echo "run ../shared/device/bundle.sh first" >&2; exit 1; }
mkdir -p .dev3
tail -c +$((40 * 1024 * 1024 + 1)) .dev1/warpxz.00 > .dev3/warpxz.00b
head -c $((40 * 1024 * 1024)) .dev1/warpxz.00 > .dev1/warpxz.00a && rm .dev1/warpxz.00 && mv .dev1/warpxz.00a .dev1/warpxz.00
mv .dev2/warpxz.01 .dev3/warpxz.01
cat > .dev3/stage.sh <<'S3'
#!/bin/bash
# Device call 2 of 3: the rest of warp's library, joined to call 1's part on the GPU machine.
set -e
[ -f /tmp/stage/warpxz.00 ] || { echo "fresh machine: make call 1 (bash .dev1/stage.sh, carry .dev1) first" >&2; exit 3; }
cat .dev3/warpxz.00b >> /tmp/stage/warpxz.00 && cp .dev3/warpxz.01 /tmp/stage/warpxz.01 && echo "stage 2 done: make call 3"
S3
sed -i 's#cat /tmp/stage/warpxz.00 .dev2/warpxz.01#cat /tmp/stage/warpxz.00 /tmp/stage/warpxz.01#' .dev2/stage.sh
du -sh .dev1 .dev2 .dev3
