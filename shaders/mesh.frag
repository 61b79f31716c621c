#version 330 core
// Studio lighting: warm key, cool fill, rim, hemisphere ambient, soft spec.
in vec3 v_world;
in vec3 v_normal;
uniform vec4 u_color;      // body tint (linear RGB) and opacity
uniform vec3 u_eye;
out vec4 frag_color;
void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 v = normalize(u_eye - v_world);
  vec3 key_dir = normalize(vec3(0.45, 0.85, 0.55));
  vec3 fill_dir = normalize(vec3(-0.6, 0.35, -0.3));
  float key = max(dot(n, key_dir), 0.0);
  float fill = max(dot(n, fill_dir), 0.0);
  float hemi = 0.5 + 0.5 * n.y;
  float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0);
  vec3 h = normalize(key_dir + v);
  float spec = pow(max(dot(n, h), 0.0), 40.0) * 0.18;
  vec3 base = u_color.rgb;
  vec3 c = base * (0.95 * key * vec3(1.0, 0.96, 0.9) + 0.28 * fill * vec3(0.75, 0.85, 1.0) +
                   mix(vec3(0.16, 0.15, 0.14), vec3(0.30, 0.33, 0.38), hemi)) +
           vec3(spec) + 0.18 * rim * vec3(0.8, 0.9, 1.0);
  frag_color = vec4(pow(c, vec3(1.0 / 2.2)), u_color.a);
}
