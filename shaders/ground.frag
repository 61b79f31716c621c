#version 330 core
// Ground plane y = 0: anti-aliased grid (0.5 m minor, 1 m major lines) that
// fades with distance. Blob shadows are multiplied on by shadow.frag.
in vec3 v_world;
uniform vec3 u_center;          // fade centre (camera target)
out vec4 frag_color;
float GridLine(vec2 p, float spacing) {
  vec2 q = p / spacing;
  vec2 w = fwidth(q);
  vec2 g = abs(fract(q - 0.5) - 0.5) / max(w, vec2(1e-4));
  return 1.0 - min(min(g.x, g.y), 1.0);
}
void main() {
  vec2 p = v_world.xz;
  float dist = length(p - u_center.xz);
  float fade = clamp(1.0 - dist / 12.0, 0.0, 1.0);
  vec3 base = vec3(0.60, 0.62, 0.65);
  vec3 c = base;
  c = mix(c, vec3(0.50, 0.52, 0.56), GridLine(p, 0.5) * fade * 0.6);
  c = mix(c, vec3(0.40, 0.42, 0.46), GridLine(p, 1.0) * fade * 0.8);
  // Fade to the backdrop colour far away.
  vec3 sky = vec3(0.78, 0.80, 0.83);
  c = mix(sky, c, clamp(1.0 - dist / 25.0, 0.0, 1.0));
  frag_color = vec4(pow(c, vec3(1.0 / 2.2)), 1.0);
}
