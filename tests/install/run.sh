#!/usr/bin/env bash
# The package as its users see it (docs/install.md; ctest: install_consumer):
#   tests/install/run.sh BUILD
# installs the build folder BUILD into a temporary prefix, builds tests/install/consumer against
# it with find_package(lost3dsg), runs it on the installed example (ingest, then one query), and
# builds the same program with pkg-config. Checks the installed command too: --version and its
# data folder. Exit 0 when all of it works. The consumer finds the models as every program of the
# build tree does: $LOST3DSG_DATA, else the checkout's data/.
set -euo pipefail
build=$(cd "${1:?usage: tests/install/run.sh BUILD}" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

fail() { echo "install test: $*" >&2; exit 1; }
# Runs a step quietly; on failure shows its output.
step() {
  local name=$1; shift
  "$@" >"$work/$name.log" 2>&1 || { cat "$work/$name.log" >&2; fail "$name failed: $*"; }
}

step install cmake --install "$build" --prefix "$prefix"
libdir=$(dirname "$(find "$prefix" -name liblost3dsg_query.a)")

version=$("$prefix/bin/lost3dsg" --version)
[[ $version =~ ^lost3dsg\ [0-9]+\.[0-9]+\.[0-9]+$ ]] || fail "lost3dsg --version printed '$version'"
status=$(env -u LOST3DSG_DATA "$prefix/bin/lost3dsg" models status || true)
[[ $status == "data folder: $prefix/share/lost3dsg/data "* ]] ||
  fail "the installed command does not use the installed data folder: $status"

step configure cmake -S "$here/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix"
step build cmake --build "$work/consumer"
example=$prefix/share/lost3dsg/examples/paper_scene.jsonl
answer=$("$work/consumer/consumer" "$work/scene.db" "$example") || fail "the consumer failed: $answer"
echo "$answer"
grep -q '^7 lines applied, 0 rejected$' <<<"$answer" || fail "the consumer did not apply the example"
# The hammer was moved from the workbench to the side table, at x 4.0..4.8, y 3.0..3.6
# (examples/paper_scene.jsonl).
grep -Eq '^[0-9]+ +hammer .* \[4\.[0-9]+, 3\.[0-9]+, ' <<<"$answer" ||
  fail "the consumer did not find the hammer on the side table"
# The build's command, which finds the models where the consumer does.
command_answer=$("$build/lost3dsg" query "$work/scene.db" "where is the hammer")
[[ ${answer#*$'\n'} == "$command_answer" ]] ||
  fail "the library and the command answer otherwise: $command_answer"
# The installed command draws its maps with the installed lost3dsg-images beside it.
"$prefix/bin/lost3dsg" draw "$work/scene.db" --map "$work/map.png" ||
  fail "the installed lost3dsg drew no map (is lost3dsg-images installed beside it?)"
[ -s "$work/map.png" ] || fail "the installed lost3dsg wrote an empty map"

# pkg-config: eval, as make does, so that the shell reads the quotes of the -D flags.
flags=$(PKG_CONFIG_PATH=$libdir/pkgconfig pkg-config --cflags --libs lost3dsg)
eval "step build-pkg-config c++ -std=c++20 \"\$here/consumer/main.cpp\" -o \"\$work/consumer-pc\" $flags"
answer_pc=$("$work/consumer-pc" "$work/scene-pc.db" "$example") || fail "the pkg-config consumer failed"
[[ $answer_pc == "$answer" ]] || fail "the pkg-config consumer answered otherwise: $answer_pc"
echo "install test: ok ($version; the find_package and pkg-config clients and the command agree)"
