#!/bin/sh
# no_libgl_loaded.sh RUNOUT LOG: an offscreen frame through `runout bench render` loads
# OSMesa and never libGL (nor GLX, OpenGL or EGL), not even through a linked library such as
# GLFW: the dynamic loader's own log says which libraries were initialised.
runout="$1"
log="$2"
LD_DEBUG=libs "$runout" bench render --grains 200 --width 64 --height 64 --size 32x16 --repeat 1 > /dev/null 2> "$log" || {
  echo "bench render failed"; tail -n 20 "$log"; exit 1; }
grep -q 'calling init: .*libOSMesa' "$log" || { echo "libOSMesa was not loaded?"; exit 1; }
if grep -E 'calling init: .*(libGL\.so|libGLX|libOpenGL|libEGL)' "$log"; then
  echo "a headless render loaded libGL"; exit 1
fi
echo "headless render: OSMesa only"
