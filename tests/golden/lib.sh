# lib.sh - sourced by the golden suites: the repository root, DRL as an
# absolute path (relative to where the suite was started), and the root
# as the working folder.  $here is the suite's own folder.
root=$(cd "$here/../.." && pwd) || exit 2
case ${DRL:-} in
    "") DRL=$root/build/drl ;;
    /*) ;;
    */*) DRL=$(pwd)/$DRL ;;
esac
cd "$root" || exit 2
