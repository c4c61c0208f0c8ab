#!/bin/sh
# The image's entrypoint: `IMAGE lslam-train ...` runs that app; anything else goes to lslam-run.
case "${1:-}" in
  lslam-*) exec "$@" ;;
esac
exec lslam-run "$@"
