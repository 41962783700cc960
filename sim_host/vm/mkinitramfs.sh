#!/bin/sh
# Build the guest initramfs: busybox-static, the CAN modules from the kernel cache, the
# payload (statically linked executables) and the guest script.
#   mkinitramfs.sh CACHE_DIR OUT.cpio GUEST_SCRIPT [PAYLOAD_FILE ...]
set -eu
CACHE=$1; OUT=$2; SCRIPT=$3; shift 3
BB=$(command -v busybox || true)
[ -n "$BB" ] && file -L "$BB" 2>/dev/null | grep -q "statically linked" || BB=/bin/busybox
[ -x "$BB" ] || { echo "vm: busybox-static missing (apt-get install busybox-static)" >&2; exit 1; }
ROOT=$(mktemp -d)
trap 'rm -rf "$ROOT"' EXIT
mkdir -p "$ROOT"/bin "$ROOT"/sbin "$ROOT"/proc "$ROOT"/sys "$ROOT"/dev "$ROOT"/tmp "$ROOT"/out "$ROOT"/lib/modules "$ROOT"/payload
cp "$BB" "$ROOT/bin/busybox"
cp "$CACHE"/modules/*.ko "$ROOT/lib/modules/"
for f in "$@"; do
  cp "$f" "$ROOT/payload/"
  strip --strip-debug "$ROOT/payload/$(basename "$f")" 2>/dev/null || true
  # dynamically linked helpers (candump): bring their shared libraries along
  if ldd "$f" >/dev/null 2>&1; then
    for lib in $(ldd "$f" | awk '/=>/ {print $3} /^[ \t]*\// {print $1}'); do
      [ -f "$lib" ] || continue
      mkdir -p "$ROOT$(dirname "$lib")"
      cp -L "$lib" "$ROOT$lib"
    done
  fi
done
cp "$SCRIPT" "$ROOT/payload/run.sh"
cat > "$ROOT/init" <<'INIT'
#!/bin/busybox sh
# First act: prove to run_vm.sh's boot watchdog that the kernel reached user space.
echo "VMGUEST-BOOT"
/bin/busybox --install -s /bin
export PATH=/bin:/sbin:/payload
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev 2>/dev/null || true
mount -t tmpfs tmp /tmp
for m in can can-raw can-dev vcan; do insmod /lib/modules/$m.ko || echo "vm-guest: insmod $m failed"; done
ip link set lo up
for i in 0 1 2; do /payload/can_hil mkvcan vcan$i || echo "vm-guest: mkvcan vcan$i failed"; done
echo "VMGUEST-READY $(uname -r)"
cd /out
sh /payload/run.sh > /out/guest.log 2>&1
echo "rc=$?" >> /out/guest.log
stty -F /dev/ttyS1 raw -echo 2>/dev/null || true
{ echo "===VM-RESULTS-BEGIN==="; tar -C /out -czf - . | base64; echo "===VM-RESULTS-END==="; } > /dev/ttyS1
sync
poweroff -f
INIT
chmod +x "$ROOT/init"
( cd "$ROOT" && find . | cpio -o -H newc --quiet ) > "$OUT"
