#!/bin/sh
# Every shipped example config (models/poseserver-*.yaml) passes `poseserver --check-config` and sends
# poses nowhere beyond this host (no ttl warning), while a ttl=1 variant is warned about. Usage: check_example_configs.sh SOURCE_DIR POSESERVER...
# (POSESERVER may be an emulator command followed by the binary).
set -u
src=$1
shift
fail=0
n=0
for cfg in "$src"/models/poseserver-*.yaml; do
  n=$((n + 1))
  err=$("$@" --config "$cfg" --check-config 2>&1 >/dev/null)
  rc=$?
  if [ "$rc" -ne 0 ]; then
    echo "FAIL $cfg: --check-config exit $rc: $err"
    fail=1
  elif [ -n "$err" ]; then
    echo "FAIL $cfg: --check-config printed: $err"
    fail=1
  else
    echo "ok   $cfg"
  fi
done
[ "$n" -gt 0 ] || { echo "FAIL no example configs in $src/models"; exit 1; }
# The control: the same demo config sending to the local network (ttl=1) must be warned about.
tmp=$(mktemp -d)
sed -e 's/ttl=0/ttl=1/' -e "s|: demo/|: $src/models/demo/|" "$src/models/poseserver-demo.yaml" >"$tmp/lan.yaml"
err=$("$@" --config "$tmp/lan.yaml" --check-config 2>&1 >/dev/null)
rm -rf "$tmp"
case "$err" in
  *"warning"*"ttl=1"*) echo "ok   a ttl=1 config is warned about" ;;
  *) echo "FAIL a ttl=1 config gave no warning: $err"; fail=1 ;;
esac
exit $fail
