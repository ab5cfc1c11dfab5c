#version 330 core
// Instanced grain discs. Per instance: centre (m), radius (m), angle (rad, counter-
// clockwise from +x), colour. u_map = (a, b, s, r_min): pixel = (a + s x, b - s y) and the
// drawn radius is max(s r, r_min) pixels.
layout(location = 0) in vec2 a_centre;
layout(location = 1) in float a_radius;
layout(location = 2) in float a_angle;
layout(location = 3) in vec4 a_colour;
uniform vec4 u_map;
uniform vec2 u_screen;
out vec2 v_local;      // pixel offset from the centre, y down
flat out float v_r;    // radius, px
flat out vec2 v_dir;   // orientation mark direction in pixel axes
flat out vec4 v_colour;
void main() {
  vec2 c = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1)) * 2.0 - 1.0;
  float r = max(u_map.z * a_radius, u_map.w);
  vec2 centre = vec2(u_map.x + u_map.z * a_centre.x, u_map.y - u_map.z * a_centre.y);
  v_local = c * (r + 1.0);  // one pixel of margin for the anti-aliased rim
  v_r = r;
  v_dir = vec2(cos(a_angle), -sin(a_angle));
  v_colour = a_colour;
  vec2 px = centre + v_local;
  gl_Position = vec4(2.0 * px.x / u_screen.x - 1.0, 1.0 - 2.0 * px.y / u_screen.y, 0.0, 1.0);
}
