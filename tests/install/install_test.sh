#!/usr/bin/env bash
# An installed build, away from the source and build trees (issue 10):
#  - `cmake --install BUILD --prefix=TMP` puts bin/mndq_* and share/mndq/ (cyclonedds*.xml,
#    maps/, plot.py) in the prefix, and `cpack -G DEB` makes mndq_<version>_<arch>.deb;
#  - then, in a mount namespace with the source and build trees hidden under empty tmpfs
#    mounts, from a temporary folder, in a clean environment (env -i: PATH the prefix's bin and
#    /usr/bin:/bin, no CYCLONEDDS_URI), the installed mndq_train trains and evaluates with
#    --map=scene2_10x10.txt (the bundled map, found by name) and with a path under the prefix,
#    --plot draws its pictures (plot.py found), a missing map still fails with exit code 2;
#  - the installed mndq_learner and one mndq_actor train over DDS (share/mndq/cyclonedds.xml:
#    127.0.0.1, no multicast; a DDS domain of their own) until --max_episodes: both exit 0, the
#    run folder has its files;
#  - the .deb: Depends names the runtime libraries' packages and python3-matplotlib, it holds
#    the same files as the prefix (./usr/bin/mndq_train, ./usr/share/mndq/cyclonedds.xml, ...),
#    and extracted with dpkg-deb -x into a folder its mndq_train finds the data beside it.
# Hiding the trees needs unshare -m (root, or a user namespace); where neither works the test
# runs with the trees reachable and says so. Kills only the pids it started.
#
#   tests/install/install_test.sh BUILD_DIR
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
build=$(cd "${1:?usage: install_test.sh BUILD_DIR}" && pwd) || exit 2

# Into a mount namespace of our own first (this script again, inside it).
if [[ -z ${MNDQ_INSTALL_TEST_NS:-} ]]; then
  for ns in "unshare -m" "unshare -r -m"; do
    if $ns sh -c "mount -t tmpfs none '$src'" 2> /dev/null; then
      MNDQ_INSTALL_TEST_NS=$ns exec $ns bash "$0" "$@"
    fi
  done
  export MNDQ_INSTALL_TEST_NS=none
fi
source "$here/../deploy/lib.sh"

tmp=$(mktemp -d)
[[ $tmp/ != "$src"/* && $tmp/ != "$build"/* ]] || { echo "FAIL: TMPDIR is inside the trees"; exit 1; }
on_exit 'kill_started; rm -rf "$tmp"'
fail_details() { tail -5 "$tmp"/*.log 2> /dev/null; }
prefix=$tmp/prefix
mkdir -p "$tmp/cwd" "$tmp/home"

# The install and the package, while the build tree is still there.
cmake --install "$build" --prefix "$prefix" > "$tmp/install.log" 2>&1 || fail "cmake --install"
cpack --config "$build/CPackConfig.cmake" -G DEB -B "$tmp/deb" > "$tmp/cpack.log" 2>&1 ||
  fail "cpack -G DEB: $(tail -3 "$tmp/cpack.log")"
deb=$(ls "$tmp"/deb/mndq_*.deb 2> /dev/null | head -1)
[[ -f $deb ]] || fail "cpack made no mndq_*.deb: $(ls "$tmp/deb")"

if [[ $MNDQ_INSTALL_TEST_NS == none ]]; then
  echo "NOTE: no mount namespace here (unshare -m): the source and build trees stay reachable"
else
  mount -t tmpfs -o size=1m,mode=755 none "$src" || fail "mount over $src"
  [[ $build == "$src"/* ]] || mount -t tmpfs -o size=1m,mode=755 none "$build" || fail "mount over $build"
  [[ -z $(find "$src" "$build" -mindepth 1 -print -quit 2> /dev/null) ]] || fail "the trees are still visible"
  echo "source and build trees hidden ($MNDQ_INSTALL_TEST_NS)"
fi
cd "$tmp/cwd" || fail "cd $tmp/cwd"
# The environment of a user who installed the package: no CYCLONEDDS_URI, nothing of ours.
# clean BIN_DIR COMMAND...: COMMAND with BIN_DIR first in PATH (exec'd: run with &, $! is
# COMMAND's own pid).
clean() { exec env -i PATH="$1:/usr/bin:/bin" HOME="$tmp/home" LANG=C.UTF-8 "${@:2}"; }

# The layout.
binaries=(mndq_train mndq_experiment mndq_learner mndq_actor mndq_monitor mndq_dashboard mndq_eval mndq_inject mndq_mapgen)
for b in "${binaries[@]}"; do [[ -x $prefix/bin/$b && ! -L $prefix/bin/$b ]] || fail "bin/$b"; done
for f in cyclonedds.xml cyclonedds-secure.xml cyclonedds-hosts.xml.template maps/scene2_10x10.txt \
  maps/scene2_20x20.txt maps/scene1_10x10.txt maps/scene1_20x20.txt maps/dyna_maze.txt \
  dashboard/index.html; do
  [[ -f $prefix/share/mndq/$f && ! -L $prefix/share/mndq/$f ]] || fail "share/mndq/$f"
done
[[ -x $prefix/share/mndq/plot.py ]] || fail "share/mndq/plot.py is not executable"
echo "prefix: $(cd "$prefix" && find . -type f | sort | tr '\n' ' ')"

# train DIR BIN_DIR MAP FLAGS...: a short mndq_train run; checks its files and map_path.
train() {
  local out=$1 bin_dir=$2 map=$3 expect_map=$4
  shift 4
  (clean "$bin_dir" mndq_train --map="$map" --episodes=20 --eval_episodes=5 --out="$out" "$@") \
    > "$out.log" 2>&1 || fail "mndq_train --map=$map $*: $(tail -3 "$out.log")"
  local f
  for f in config.json episodes.csv eval.json trajectory.csv risk.csv; do
    [[ -s $out/$f ]] || fail "mndq_train --map=$map: no $f"
  done
  grep -q "\"map_path\": \"$expect_map\"" "$out/config.json" ||
    fail "mndq_train --map=$map: $(grep map_path "$out/config.json"), not $expect_map"
}
maps=$prefix/share/mndq/maps
train "$tmp/cwd/by_name" "$prefix/bin" scene2_10x10.txt "$maps/scene2_10x10.txt" --plot
for f in trajectory.png curves.png risk.png; do
  [[ -s $tmp/cwd/by_name/$f ]] || fail "mndq_train --plot: no $f ($(tail -2 "$tmp/cwd/by_name.log"))"
done
echo "mndq_train --map=scene2_10x10.txt --plot: the bundled map, plot.py drew its pictures"
train "$tmp/cwd/by_path" "$prefix/bin" "$maps/scene1_10x10.txt" "$maps/scene1_10x10.txt"
echo "mndq_train --map=$maps/scene1_10x10.txt: trained"
(clean "$prefix/bin" mndq_train --map=no_such_map.txt --episodes=1 --out="$tmp/cwd/none") \
  > "$tmp/none.log" 2>&1
rc=$?
[[ $rc == 2 ]] && grep -q no_such_map.txt "$tmp/none.log" || fail "a missing map: exit $rc, $(tail -1 "$tmp/none.log")"
echo "mndq_train --map=no_such_map.txt: exit 2, naming it"
(clean "$prefix/bin" mndq_experiment --suite=ablation --seeds=1 --episodes=5 --eval_episodes=2 \
  --sizes=10x10 --jobs=1 --out="$tmp/cwd/exp") > "$tmp/exp.log" 2>&1 ||
  fail "mndq_experiment with its default --maps_dir: $(tail -3 "$tmp/exp.log")"
[[ -s $tmp/cwd/exp/table2.csv ]] || fail "mndq_experiment: no table2.csv"
grep -q "$maps/scene2_10x10.txt" "$tmp/cwd/exp/seed1/scene2_10x10/mndq/config.json" ||
  fail "mndq_experiment: the run did not read the bundled map"
(clean "$prefix/bin" mndq_experiment --suite=ablation --seeds=1 --episodes=5 --sizes=10x10 \
  --maps_dir=no_such_dir --out="$tmp/cwd/exp2") > "$tmp/exp2.log" 2>&1
rc=$?
[[ $rc == 2 ]] && grep -q no_such_dir "$tmp/exp2.log" ||
  fail "mndq_experiment --maps_dir=no_such_dir: exit $rc, $(tail -1 "$tmp/exp2.log")"
echo "mndq_experiment: the default --maps_dir finds the bundled maps; a named folder is never replaced"

# A learner and an actor over DDS, on a domain no other test uses (launch_test 100-149,
# security_test 180-219, the rest 0).
domain=$((150 + $$ % 30))
run="installtest-$$"
clean "$prefix/bin" mndq_learner --run_id="$run" --dds_domain="$domain" --map=scene2_10x10.txt \
  --max_episodes=200 --max_seconds=50 --stats_interval_ms=200 --out="$tmp/cwd/dist" \
  > "$tmp/learner.log" 2>&1 &
learner=$!
started "$learner"
clean "$prefix/bin" mndq_actor --run_id="$run" --actor_id=0 --dds_domain="$domain" --wait_s=20 \
  > "$tmp/actor.log" 2>&1 &
actor=$!
started "$actor"
wait "$learner"
rc=$?
((rc == 0)) || fail "mndq_learner: exit $rc"
wait_gone 15 "$actor" || fail "the actor did not stop with the learner"
wait "$actor"
rc=$?
((rc == 0)) || fail "mndq_actor: exit $rc"
uri="file://$prefix/share/mndq/cyclonedds.xml"
grep -q "configuration $uri" "$tmp/learner.log" || fail "the learner did not use $uri"
summary=$(grep "^run $run:" "$tmp/learner.log")
episodes=$(awk '{print $3}' <<< "$summary")
[[ -n $episodes ]] && ((episodes >= 200)) || fail "the learner's summary: '$summary'"
for f in config.json episodes.csv stats.csv eval.json trajectory.csv checkpoint.pb; do
  [[ -s $tmp/cwd/dist/$f ]] || fail "the learner did not write $f"
done
echo "mndq_learner + mndq_actor over DDS ($uri, domain $domain): $summary"

# The .deb.
info=$(dpkg-deb -I "$deb")
depends=$(sed -n 's/^ Depends: //p' <<< "$info")
[[ -n $depends ]] || fail "dpkg-deb -I: no Depends: $info"
names=$(tr ',|' '\n\n' <<< "$depends" | awk '{print $1}')
for p in libddsc0debian libprotobuf libabsl libgflags libgoogle-glog libstdc++6 libc6 python3 \
  python3-matplotlib python3-numpy; do
  grep -qxE "$(sed 's/[+.]/\\&/g' <<< "$p")[0-9a-z.]*" <<< "$names" || fail "Depends lacks $p: $depends"
done
echo "$(basename "$deb"): Depends: $depends"
dpkg-deb -c "$deb" | awk '$1 !~ /^d/ {print $6}' | sed 's|^\./usr/||' | sort > "$tmp/deb_files"
(cd "$prefix" && find . -type f | sed 's|^\./||' | sort) > "$tmp/prefix_files"
for f in bin/mndq_train share/mndq/cyclonedds.xml share/mndq/plot.py share/mndq/maps/scene2_20x20.txt; do
  grep -qx "$f" "$tmp/deb_files" || fail "dpkg-deb -c does not list ./usr/$f"
done
diff "$tmp/prefix_files" "$tmp/deb_files" > "$tmp/files.diff" ||
  fail "the .deb and the install hold different files: $(cat "$tmp/files.diff")"
dpkg-deb -x "$deb" "$tmp/root" || fail "dpkg-deb -x"
train "$tmp/cwd/from_deb" "$tmp/root/usr/bin" scene2_10x10.txt \
  "$tmp/root/usr/share/mndq/maps/scene2_10x10.txt" --plot
[[ -s $tmp/cwd/from_deb/trajectory.png ]] || fail "the .deb's mndq_train --plot drew nothing"
echo "the .deb extracted: its mndq_train found its map and plot.py under $tmp/root/usr/share/mndq"

# The Python module (docs/python.md), from the prefix and from the extracted .deb, with the
# trees hidden: imported from there (not the build tree), a world stepped. After the file lists
# are compared: PYTHONDONTWRITEBYTECODE keeps __pycache__ out of them anyway.
for root in "$prefix" "$tmp/root/usr"; do
  pypath=$root/lib/python3/dist-packages
  ls "$pypath"/mndq/_mndq*.so > /dev/null 2>&1 || fail "no $pypath/mndq/_mndq*.so"
  (clean "$root/bin" env PYTHONDONTWRITEBYTECODE=1 PYTHONPATH="$pypath" /usr/bin/python3 -c "
import mndq
env = mndq.GridWorld('$root/share/mndq/maps/scene2_10x10.txt')
obs, info = env.reset(seed=1)
print(mndq.__file__, env.step(0)[0].tolist())") > "$tmp/python.log" 2>&1 ||
    fail "import mndq from $pypath: $(tail -3 "$tmp/python.log")"
  grep -q "^$pypath/mndq/__init__.py" "$tmp/python.log" ||
    fail "mndq came from elsewhere: $(cat "$tmp/python.log")"
done
echo "import mndq: from the prefix and from the .deb (PYTHONPATH=<prefix>/lib/python3/dist-packages)"
echo "PASS"
