#!/usr/bin/env bash
# The README main job: set up whatever is missing, then run the composed cell
# (ros2 run mka_bringup cell) on the bundled recording: fake camera -> keypoint_node ->
# grasp_node -> driver_node -> sim_cell_node (the MuJoCo cell: UR driver interface and the
# Inspire hand over Modbus; it judges each grasp). Prints the report and writes it, the
# overlays and a recording of every topic under out/cell/<time>/. Extra arguments go to
# the cell (e.g. --task "Click Flashlight" --checkpoint FILE, --world fake_arm).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
# shellcheck disable=SC1091
source scripts/env.sh
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
exec install/mka_bringup/lib/mka_bringup/cell "$@"
