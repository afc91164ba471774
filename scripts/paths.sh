# Sourced by the scripts: where the package builds. The CMake build tree is $PPOS_BUILD_DIR
# (default build/); catkin's devel space, which `source <devel>/setup.bash` puts on the ROS paths,
# is beside it (build/ -> devel/, build-x/ -> devel-x/; any other name: inside it), so that it is
# not below the package's build/ directory, where rosrun does not look for executables.
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PPOS_BUILD_DIR:-$root/build}"
case "$(basename "$build")" in
  build*) devel="$(dirname "$build")/devel$(basename "$build" | sed 's/^build//')" ;;
  *) devel="$build/devel" ;;
esac
devel="${PPOS_DEVEL_DIR:-$devel}"
