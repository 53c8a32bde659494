#!/usr/bin/env bash
# Builds bench.cpp against Pinocchio and CppADCodeGen installed from PyPI wheels into a
# virtual environment, and runs it on the Panda and UR5 of example-robot-data.
#
#   benches/pinocchio/run.sh                 # wall clock, ns per state
#   benches/pinocchio/run.sh --instructions  # callgrind, instructions per state
#
# Needs python3 with venv, g++, and valgrind for --instructions. Everything is written under
# target/pinocchio-bench (or $PINOCCHIO_BENCH_DIR), including the libraries CppADCodeGen
# generates and compiles.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
work=${PINOCCHIO_BENCH_DIR:-$here/../../../target/pinocchio-bench}
mkdir -p "$work"
work=$(cd "$work" && pwd)

if [ ! -x "$work/venv/bin/python" ]; then
  python3 -m venv "$work/venv"
fi
"$work/venv/bin/pip" install -q pin==4.1.0 cmeel-cppad==20250000.2 cmeel-cppadcodegen==2.4.3 \
  cmeel-eigen==3.4.1 cmeel-urdfdom-headers==3.0.0 example-robot-data==6.0.0
prefix=$(echo "$work"/venv/lib/python3*/site-packages/cmeel.prefix)

if [ ! -x "$work/bench" ] || [ "$here/bench.cpp" -nt "$work/bench" ]; then
  echo "building bench.cpp (several minutes: Pinocchio and CppAD are templates)" >&2
  # The definitions Pinocchio's CMake package exports (lib/cmake/pinocchio).
  g++ -O3 -std=c++17 -DNDEBUG \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
    -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION -DPINOCCHIO_WITH_URDFDOM \
    -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3 -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 \
    -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0 \
    -I"$prefix/include" -I"$prefix/include/eigen3" -I"$prefix/include/urdfdom" \
    -I"$prefix/include/urdfdom_headers" \
    "$here/bench.cpp" -o "$work/bench" -L"$prefix/lib" -Wl,-rpath,"$prefix/lib" \
    -lpinocchio_parsers -lpinocchio_default -lurdfdom_model -lcppad_lib -ldl
fi

robots=$prefix/share/example-robot-data/robots
# The bare arms of models/panda.plant and models/ur5.plant: the Panda's fingers are locked
# (the hand's inertia then belongs to the flange), the tool frames are the flange and tool0.
arms=(
  "panda $robots/panda_description/urdf/panda.urdf panda_link8 panda_finger_joint1 panda_finger_joint2"
  "ur5 $robots/ur_description/urdf/ur5_robot.urdf tool0"
)
measurements=("inverse_dynamics native" "inverse_dynamics cppadcg" "mass_matrix native"
  "mass_matrix cppadcg" "gravity_torque native" "gravity_torque cppadcg" "tool_jacobian native"
  "tool_jacobian cppadcg" "coriolis_matrix native")

cd "$work"
for arm in "${arms[@]}"; do
  read -r -a args <<<"$arm"
  if [ "${1:-}" = "--instructions" ]; then
    for name in "${measurements[@]}"; do
      out=$work/callgrind.out
      valgrind --tool=callgrind --callgrind-out-file="$out" --toggle-collect='*instruction_pass*' \
        ./bench "${args[@]}" --instructions "$name" >/dev/null 2>&1
      total=$(awk '/^(summary|totals):/ {print $2; exit}' "$out")
      awk -v robot="${args[0]}" -v name="$name" -v total="$total" \
        'BEGIN { printf "%s %-26s %10.1f instructions per state\n", robot, name, total / 1024 }'
      rm -f "$out"
    done
  else
    ./bench "${args[@]}"
  fi
done
