# Sourced by the scripts: quiets Mesa's Wayland probe ("XDG_RUNTIME_DIR is invalid")
# on headless machines by giving it a private runtime folder.
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  XDG_RUNTIME_DIR="$(mktemp -d)"
  export XDG_RUNTIME_DIR
fi
