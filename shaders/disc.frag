#version 330 core
// A disc with an anti-aliased rim; from 3 px radius up, a darker rim line and an
// orientation mark (a radius along the grain's angle) so rotation shows.
in vec2 v_local;
flat in float v_r;
flat in vec2 v_dir;
flat in vec4 v_colour;
uniform int u_points;
out vec4 o_colour;
void main() {
  // gl_PointCoord runs from the sprite's top-left corner, y down like our pixels
  vec2 p = u_points == 1 ? (gl_PointCoord - 0.5) * (2.0 * v_r + 1.0) : v_local;
  float d = length(p);
  float alpha = clamp(v_r + 0.5 - d, 0.0, 1.0);
  if (alpha <= 0.0) discard;
  vec3 c = v_colour.rgb;
  if (v_r >= 3.0) {
    float along = clamp(dot(p, v_dir), 0.0, v_r);
    float across = length(p - along * v_dir);
    float w = max(0.12 * v_r, 0.6);
    float mark = clamp(w - across + 0.5, 0.0, 1.0);
    float rim = clamp(d - (v_r - max(0.1 * v_r, 0.8)) + 0.5, 0.0, 1.0);
    c = mix(c, c * 0.35, max(mark, rim * 0.6));
  }
  o_colour = vec4(c, alpha * v_colour.a);
}
