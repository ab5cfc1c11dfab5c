#version 330 core
// Grain discs, one per instance. Per instance: centre (m), radius (m), angle (rad,
// counter-clockwise from +x), colour. u_map = (a, b, s, r_min), u_turn = (c, sn): the centre
// turned clockwise into the world frame, X = c x + sn y, Y = -sn x + c y, then pixel =
// (a + s X, b - s Y); the drawn radius is max(s r, r_min) pixels.
// u_points = 1: each disc is one point sprite (far cheaper on llvmpipe for small discs);
// u_points = 0: each disc is a 4-vertex triangle strip (for discs beyond the point size limit).
layout(location = 0) in vec2 a_centre;
layout(location = 1) in float a_radius;
layout(location = 2) in float a_angle;
layout(location = 3) in vec4 a_colour;
uniform vec4 u_map;
uniform vec2 u_turn;
uniform vec2 u_screen;
uniform int u_points;
out vec2 v_local;      // pixel offset from the centre, y down (quad path)
flat out float v_r;    // radius, px
flat out vec2 v_dir;   // orientation mark direction in pixel axes
flat out vec4 v_colour;
void main() {
  float r = max(u_map.z * a_radius, u_map.w);
  vec2 world = vec2(u_turn.x * a_centre.x + u_turn.y * a_centre.y, -u_turn.y * a_centre.x + u_turn.x * a_centre.y);
  vec2 centre = vec2(u_map.x + u_map.z * world.x, u_map.y - u_map.z * world.y);
  v_r = r;
  float ca = cos(a_angle), sa = sin(a_angle);
  v_dir = vec2(u_turn.x * ca + u_turn.y * sa, u_turn.y * ca - u_turn.x * sa);
  v_colour = a_colour;
  vec2 px = centre;
  if (u_points == 1) {
    gl_PointSize = 2.0 * r + 1.0;  // half a pixel of margin: the anti-aliased rim ends at r + 0.5
    v_local = vec2(0.0);
  } else {
    vec2 c = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1)) * 2.0 - 1.0;
    v_local = c * (r + 0.5);
    px += v_local;
  }
  gl_Position = vec4(2.0 * px.x / u_screen.x - 1.0, 1.0 - 2.0 * px.y / u_screen.y, 0.0, 1.0);
}
