#!/usr/bin/env bash
# Proves the README's two commands on a pristine Debian 12: builds a minimal bookworm root with
# debootstrap, copies the committed tree into it (git archive HEAD, so uncommitted changes are not
# tested), and runs `bash scripts/run-main.sh` and then `bash scripts/test.sh` inside it as root
# with a clean environment. Prints a PASS/FAIL summary with the time of each step.
# Needs root and network access to the Debian mirror; the full run takes tens of minutes (about
# an hour and a half on 2 cores). Run it niced on a shared machine:
#   nice -n 19 bash scripts/check-fresh-debian.sh [--main-only] [--keep] >fresh.log 2>&1
# Options:
#   --main-only  run only scripts/run-main.sh (the main job), not scripts/test.sh
#   --keep       keep the root afterwards (its path is printed); it is removed by default
# Environment:
#   HITASK_DEBIAN_MIRROR  mirror for debootstrap and apt (default http://deb.debian.org/debian)
#   HITASK_FRESH_PARENT   where the root is created (default /var/tmp; needs about 5 GB)
set -euo pipefail

usage() { sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0"; }
main_only=false
keep=false
for arg in "$@"; do
  case ${arg} in
    --main-only) main_only=true ;;
    --keep) keep=true ;;
    -h | --help) usage; exit 0 ;;
    *) echo "check-fresh-debian: unknown option '${arg}'" >&2; usage >&2; exit 2 ;;
  esac
done

mirror=${HITASK_DEBIAN_MIRROR:-http://deb.debian.org/debian}
parent=${HITASK_FRESH_PARENT:-/var/tmp}
say() { echo "check-fresh-debian: $*"; }
elapsed() { printf '%dm%02ds' $(($1 / 60)) $(($1 % 60)); }

if ((EUID != 0)); then
  say "must run as root (debootstrap, mount, chroot)" >&2
  exit 2
fi
cd "$(dirname "$0")/.."
repo=$(pwd)
command -v git >/dev/null || { say "needs git on this machine (git archive HEAD)" >&2; exit 2; }
head=$(git -C "${repo}" rev-parse --short HEAD)
if [[ -n $(git -C "${repo}" status --porcelain --untracked-files=no) ]]; then
  say "note: the working tree has uncommitted changes; testing HEAD ${head} only"
fi
if ! command -v debootstrap >/dev/null; then
  say "installing debootstrap"
  DEBIAN_FRONTEND=noninteractive apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends debootstrap
fi

root=$(mktemp -d "${parent}/hitask-fresh.XXXXXX")
mounted=()  # mount points inside ${root}, in mount order
# kill_in_root <signal>: signals every process whose root directory is ${root}.
kill_in_root() {
  local p found=1
  for p in /proc/[0-9]*; do
    if [[ $(readlink "${p}/root" 2>/dev/null) == "${root}" ]]; then
      kill "-$1" "${p#/proc/}" 2>/dev/null && found=0
    fi
  done
  return "${found}"
}
cleanup() {
  local status=$? i
  if kill_in_root TERM; then  # interrupted: stop what still runs inside before unmounting
    sleep 5
    kill_in_root KILL && sleep 1
  fi
  for ((i = ${#mounted[@]} - 1; i >= 0; --i)); do
    umount "${mounted[i]}" 2>/dev/null || umount -l "${mounted[i]}" ||
      say "could not unmount ${mounted[i]}" >&2
  done
  if grep -q " ${root}/" /proc/self/mounts; then
    say "something is still mounted under ${root}; not removing it" >&2
  elif [[ ${keep} == true ]]; then
    say "kept the root: ${root}"
  else
    rm -rf --one-file-system "${root}"
  fi
  exit "${status}"
}
trap cleanup EXIT
trap 'say "interrupted"; exit 130' INT
trap 'say "terminated"; exit 143' TERM

start=${SECONDS}
results=()
failed=""
# step <name> <command...>: runs one step and records its result and time. The step functions
# check every command themselves: errexit does not apply inside a command whose status is tested.
step() {
  local name=$1 t0=${SECONDS} rc=0
  shift
  say "=== ${name}"
  "$@" || rc=$?
  results+=("$(printf '%-12s %s %s' "${name}" "$( ((rc == 0)) && echo PASS || echo FAIL)" \
    "$(elapsed $((SECONDS - t0)))")")
  if ((rc != 0)) && [[ -z ${failed} ]]; then
    failed=${name}
  fi
}

prepare_root() {
  chmod 755 "${root}" || return 1  # apt's download methods run as the _apt user
  debootstrap --variant=minbase bookworm "${root}" "${mirror}" || return 1
  cp -L /etc/resolv.conf "${root}/etc/resolv.conf" || return 1
  mkdir -p "${root}/src" || return 1
  git -C "${repo}" archive --format=tar HEAD | tar -x -C "${root}/src" || return 1
  mount -t proc proc "${root}/proc" || return 1
  mounted+=("${root}/proc")
  mount -t sysfs sysfs "${root}/sys" || return 1
  mounted+=("${root}/sys")
  mount --bind /dev "${root}/dev" || return 1
  mounted+=("${root}/dev")
  mount --bind /dev/pts "${root}/dev/pts" || return 1
  mounted+=("${root}/dev/pts")
}
# in_root <command line>: as the README says: from the top folder, as root, clean environment.
# In the background with a wait, so that INT/TERM reach the traps at once (apt-get, for one,
# holds off SIGINT while dpkg runs); cleanup stops what runs inside.
in_root() {
  chroot "${root}" env -i HOME=/root PATH=/usr/sbin:/usr/bin:/sbin:/bin \
    bash -c "cd /src && $1" </dev/null &
  wait "$!"
}
main_job() {
  in_root 'bash scripts/run-main.sh' || return 1
  in_root 'ls -l out/table2_point_to_point/ && test -s out/table2_point_to_point/fig4.png &&
    test -s out/table2_point_to_point/positions.png'
}

say "root ${root}, HEAD ${head}, mirror ${mirror}"
step debootstrap prepare_root
[[ -n ${failed} ]] || step run-main.sh main_job
[[ -n ${failed} || ${main_only} == true ]] || step test.sh in_root 'bash scripts/test.sh'

say "----- summary (HEAD ${head}$([[ ${main_only} == true ]] && echo ', --main-only'))"
for line in "${results[@]}"; do say "${line}"; done
if [[ -z ${failed} ]]; then
  say "PASS in $(elapsed $((SECONDS - start)))"
else
  say "FAIL (${failed}) after $(elapsed $((SECONDS - start)))"
  exit 1
fi
