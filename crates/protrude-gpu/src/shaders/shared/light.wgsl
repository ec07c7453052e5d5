// light.wgsl: the colours of sunlight and of the sky (issue 11), defined once for
// every shader that paints them: common.wgsl's `shade` and `sky`, and the viewer's
// fallback sky (protrude-viewer's compose.wgsl). The GPU twin of protrude's
// `light.rs` constants (keep in sync; a test compares them through naga). Stored
// bytes, not linear light, as the colour target holds them. No bindings, so any
// module can import it.

const SUN_COLOR = vec3<f32>(0.95, 0.86, 0.7);
const SKY_AMBIENT = vec3<f32>(0.4, 0.46, 0.56);
const BOUNCE_AMBIENT = vec3<f32>(0.12, 0.1, 0.08);
const SKY_HORIZON = vec3<f32>(0.78, 0.85, 0.93);
const SKY_ZENITH = vec3<f32>(0.25, 0.45, 0.80);
const SKY_BELOW = vec3<f32>(0.7, 0.78, 0.86);
const SUN_GLOW = vec3<f32>(0.45, 0.35, 0.15);
