#!/usr/bin/env bash
# Makes ParaView 5.11's pvpython usable on Debian 12 beside libvtk9-dev.
#
#   Scripts/install-paraview.sh [PREFIX]
#
# Debian's `paraview` conflicts with libvtk9-dev and `python3-paraview` with
# python3-vtk9, so both are downloaded with apt-get and unpacked with dpkg -x
# into PREFIX/root (default: ${SHAPESIM_BUILD_DIR:-<source>/build}/paraview-prefix),
# while their runtime dependencies are installed normally, minus any whose
# installation would remove a package. Run it through Scripts/pvpython.sh.
#
# Idempotent (a stamp records what was done; a second run only checks it) and
# non-interactive; needs root (or sudo) only when dependencies are missing.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
prefix="${1:-${SHAPESIM_PARAVIEW_PREFIX:-${SHAPESIM_BUILD_DIR:-$here/build}/paraview-prefix}}"
mkdir -p "$prefix"
prefix="$(cd "$prefix" && pwd)"
debs="$prefix/debs"
root="$prefix/root"
stamp="$prefix/installed.stamp"
unpacked=(paraview python3-paraview)

log() { echo "install-paraview: $*" >&2; }

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
apt_opts=(-o DPkg::Lock::Timeout=600)
# As root, apt's download sandbox user (_apt) cannot write into our cache.
if [ "$(id -u)" -eq 0 ]; then apt_opts+=(-o APT::Sandbox::User=root); fi

# True when package $1 is installed (or provided by an installed package)
# in a version satisfying "$2 $3" (e.g. ">= 2.0"; both empty: any version);
# prints the name of the installed package that satisfies it.
installed_ok() {
  local name="$1" op="${2:-}" want="${3:-}" status version
  status="$(dpkg-query -W -f='${Status}|${Version}' "$name" 2>/dev/null || true)"
  if [[ "$status" == "install ok installed|"* ]]; then
    version="${status#*|}"
    [ -z "$op" ] || dpkg --compare-versions "$version" "$op" "$want" || return 1
    echo "$name"
    return 0
  fi
  # Virtual package (e.g. tclsh): an installed package must provide it.
  [ -z "$op" ] || return 1
  dpkg-query -W -f='${Status}|${Package}|${Provides}\n' 2>/dev/null |
    awk -F'|' -v want="$name" '$1 == "install ok installed" {
      n = split($3, provided, ","); for (i = 1; i <= n; i++) {
        sub(/\(.*\)/, "", provided[i]); gsub(/[[:space:]]/, "", provided[i])
        if (provided[i] == want && !found) { print $2; found = 1 } } }
      END { exit !found }' 
}

# Fast path: everything done before and still in place (one dpkg-query call).
if [ -f "$stamp" ] && [ -x "$root/usr/bin/pvpython3.11" ]; then
  mapfile -t deps < <(sed -n 's/^dependency //p' "$stamp")
  present=0
  if ((${#deps[@]})); then
    present="$(dpkg-query -W -f='${Status}\n' "${deps[@]}" 2>/dev/null | grep -c '^install ok installed$' || true)"
  fi
  if [ "$present" -eq "${#deps[@]}" ]; then
    log "already installed in $prefix ($(sed -n 's/^version //p' "$stamp"))"
    exit 0
  fi
  log "some recorded dependencies are no longer installed; redoing the installation"
fi

# 1. The two packages, downloaded (not installed) into a cache.
mkdir -p "$debs"
have_debs() {
  local p
  for p in "${unpacked[@]}"; do
    compgen -G "$debs/${p}_*.deb" > /dev/null || return 1
  done
}
if ! have_debs; then
  log "downloading ${unpacked[*]} into $debs"
  if ! (cd "$debs" && apt-get "${apt_opts[@]}" download -qq "${unpacked[@]}"); then
    log "download failed; refreshing the package lists and retrying"
    $sudo apt-get "${apt_opts[@]}" update -qq
    (cd "$debs" && apt-get "${apt_opts[@]}" download -qq "${unpacked[@]}")
  fi
fi
deb_files=()
for p in "${unpacked[@]}"; do
  # Newest cached version of each package.
  deb_files+=("$(ls -1 "$debs/${p}_"*.deb | sort -V | tail -n 1)")
done
version="$(dpkg-deb -f "${deb_files[0]}" Version)"

# 2. Their runtime dependencies, installed normally. Per Depends group (a | b):
# skip it when an alternative is already satisfied, else take the first one.
needed=()
while IFS= read -r group; do
  group="$(echo "$group" | sed 's/^[[:space:]]*//; s/[[:space:]]*$//')"
  [ -n "$group" ] || continue
  satisfied=0 first=""
  IFS='|' read -ra alternatives <<< "$group"
  for alternative in "${alternatives[@]}"; do
    # "name[:any] [(op version)]"
    read -r name op want <<< "$(echo "$alternative" | sed 's/[()]/ /g')"
    name="${name%:any}"
    for p in "${unpacked[@]}"; do
      if [ "$name" = "$p" ]; then continue 2; fi
    done
    if installed_ok "$name" "${op:-}" "${want:-}" > /dev/null; then satisfied=1; break; fi
    [ -n "$first" ] || first="$name"
  done
  if ((!satisfied)) && [ -n "$first" ]; then needed+=("$first"); fi
done < <(for f in "${deb_files[@]}"; do dpkg-deb -f "$f" Depends | tr ',' '\n'; done | sort -u)

removals() { # packages apt would remove to install "$@"
  apt-get "${apt_opts[@]}" -s install --no-install-recommends "$@" 2>/dev/null |
    sed -n 's/^Remv \([^ ]*\).*/\1/p'
}
if ((${#needed[@]})); then
  if ! apt-get -s install --no-install-recommends "${needed[@]}" > /dev/null 2>&1; then
    $sudo apt-get "${apt_opts[@]}" update -qq
  fi
  if [ -n "$(removals "${needed[@]}")" ]; then
    # Find the culprits one by one and leave them out.
    kept=()
    for p in "${needed[@]}"; do
      removed="$(removals "$p" | tr '\n' ' ')"
      if [ -n "$removed" ]; then
        log "not installing $p: it would remove $removed"
      else
        kept+=("$p")
      fi
    done
    needed=("${kept[@]}")
  fi
fi
if ((${#needed[@]})); then
  log "installing runtime dependencies: ${needed[*]}"
  $sudo apt-get "${apt_opts[@]}" install -y -qq --no-install-recommends "${needed[@]}" >&2
fi

# 3. Unpack both into the private root, atomically (no half-unpacked root).
rm -rf "$root.partial"
mkdir -p "$root.partial"
for f in "${deb_files[@]}"; do
  log "unpacking $(basename "$f")"
  dpkg -x "$f" "$root.partial"
done
rm -rf "$root"
mv "$root.partial" "$root"

# 4. Check that it starts and imports paraview.simple, then stamp.
if ! SHAPESIM_PARAVIEW_PREFIX="$prefix" "$here/Scripts/pvpython.sh" \
    -c 'import paraview.simple; print(paraview.simple.GetParaViewVersion())' >&2; then
  log "pvpython in $root does not start"
  exit 1
fi
{
  echo "version $version"
  for f in "${deb_files[@]}"; do
    dpkg-deb -f "$f" Depends | tr ',' '\n' | sed 's/|.*//; s/(.*)//; s/:any//; s/[[:space:]]//g' |
      grep -v -x -E "$(IFS='|'; echo "${unpacked[*]}")" | grep -v '^$' || true
  done | sort -u | while read -r dep; do
    # Record the installed package satisfying each (its provider for a virtual one),
    # and only what is satisfied now (a left-out culprit would make the stamp stale forever).
    if provider="$(installed_ok "$dep")"; then echo "dependency $provider"; fi
  done
} > "$stamp.partial"
mv "$stamp.partial" "$stamp"
log "ParaView $version ready in $prefix (size $(du -sh "$root" | cut -f1))"
