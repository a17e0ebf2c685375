// Instanced, antialiased 2-D shapes for the arm view: each instance is a quad around its
// shape, and the fragment shader shades it from the signed distance in pixels. WebGL2
// compatible: one uniform buffer, per-instance vertex attributes, no storage buffers.

struct View {
    // World point at the view's centre, m.
    centre: vec2<f32>,
    // Half the view's size, physical px.
    half_px: vec2<f32>,
    // Physical pixels per metre.
    px_per_m: f32,
    // 1 when the target stores linear colour (an sRGB format), 0 when it stores gamma.
    linear_out: f32,
    pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> view: View;

struct Shape {
    @location(0) p0: vec2<f32>,
    @location(1) p1: vec2<f32>,
    @location(2) size: vec2<f32>,
    @location(3) px: vec2<f32>,
    @location(4) fill: vec4<f32>,
    @location(5) stroke: vec4<f32>,
};

struct Varying {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec2<f32>,
    @location(1) @interpolate(flat) p0: vec2<f32>,
    @location(2) @interpolate(flat) p1: vec2<f32>,
    // Half extents in m, after the smallest on-screen size is applied.
    @location(3) @interpolate(flat) size: vec2<f32>,
    // Outline width, px.
    @location(4) @interpolate(flat) outline: f32,
    @location(5) @interpolate(flat) fill: vec4<f32>,
    @location(6) @interpolate(flat) stroke: vec4<f32>,
};

fn corner(i: u32) -> vec2<f32> {
    var c = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    return c[i];
}

fn to_clip(w: vec2<f32>) -> vec4<f32> {
    return vec4<f32>((w - view.centre) * view.px_per_m / view.half_px, 0.0, 1.0);
}

// The margin around a shape's quad that its outline and antialiasing need, m.
fn margin(s: Shape) -> f32 {
    return (s.px.x + 1.5) / view.px_per_m;
}

fn make_varying(s: Shape, world: vec2<f32>, size: vec2<f32>) -> Varying {
    var v: Varying;
    v.clip = to_clip(world);
    v.world = world;
    v.p0 = s.p0;
    v.p1 = s.p1;
    v.size = size;
    v.outline = s.px.x;
    v.fill = s.fill;
    v.stroke = s.stroke;
    return v;
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let low = c / 12.92;
    let high = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(high, low, c <= vec3<f32>(0.04045));
}

// Premultiplied gamma colour to what the target stores.
fn output(c: vec4<f32>) -> vec4<f32> {
    if (view.linear_out < 0.5 || c.a <= 0.0) {
        return c;
    }
    return vec4<f32>(srgb_to_linear(c.rgb / c.a) * c.a, c.a);
}

// Fill inside, outline over the last `outline` px, antialiased over one pixel.
fn shade(sd_px: f32, v: Varying) -> vec4<f32> {
    let coverage = clamp(0.5 - sd_px, 0.0, 1.0);
    var c = v.fill;
    if (v.outline > 0.0) {
        c = mix(v.fill, v.stroke, clamp(sd_px + v.outline + 0.5, 0.0, 1.0));
    }
    return output(c * coverage);
}

// Capsule: the segment p0–p1 widened by a half width.
@vertex
fn vs_capsule(@builtin(vertex_index) i: u32, s: Shape) -> Varying {
    let d = s.p1 - s.p0;
    let len = length(d);
    var dir = vec2<f32>(1.0, 0.0);
    if (len > 1e-6) {
        dir = d / len;
    }
    let n = vec2<f32>(-dir.y, dir.x);
    let half = max(s.size.x, s.px.y / view.px_per_m);
    let m = half + margin(s);
    let c = corner(i);
    let w = mix(s.p0, s.p1, c.x * 0.5 + 0.5) + dir * (c.x * m) + n * (c.y * m);
    return make_varying(s, w, vec2<f32>(half, 0.0));
}

@fragment
fn fs_capsule(v: Varying) -> @location(0) vec4<f32> {
    let pa = v.world - v.p0;
    let ba = v.p1 - v.p0;
    let h = clamp(dot(pa, ba) / max(dot(ba, ba), 1e-12), 0.0, 1.0);
    let dist = length(pa - ba * h);
    return shade((dist - v.size.x) * view.px_per_m, v);
}

// Box: centre p0, first axis p1 (unit), half extents size.
@vertex
fn vs_box(@builtin(vertex_index) i: u32, s: Shape) -> Varying {
    let u = s.p1;
    let n = vec2<f32>(-u.y, u.x);
    let m = margin(s);
    let c = corner(i);
    let w = s.p0 + u * (c.x * (s.size.x + m)) + n * (c.y * (s.size.y + m));
    return make_varying(s, w, s.size);
}

@fragment
fn fs_box(v: Varying) -> @location(0) vec4<f32> {
    let r = v.world - v.p0;
    let n = vec2<f32>(-v.p1.y, v.p1.x);
    let q = abs(vec2<f32>(dot(r, v.p1), dot(r, n))) - v.size;
    let sd = length(max(q, vec2<f32>(0.0))) + min(max(q.x, q.y), 0.0);
    return shade(sd * view.px_per_m, v);
}

// Disc: centre p0, radius size.x.
@vertex
fn vs_disc(@builtin(vertex_index) i: u32, s: Shape) -> Varying {
    let r = max(s.size.x, s.px.y / view.px_per_m);
    let w = s.p0 + corner(i) * (r + margin(s));
    return make_varying(s, w, vec2<f32>(r, 0.0));
}

@fragment
fn fs_disc(v: Varying) -> @location(0) vec4<f32> {
    return shade((length(v.world - v.p0) - v.size.x) * view.px_per_m, v);
}

// Grid: the whole view, background `fill`, lines every size.x m in `stroke` (every fifth
// brighter, the axes through the shoulder brightest), px.x px wide.
@vertex
fn vs_grid(@builtin(vertex_index) i: u32, s: Shape) -> Varying {
    let c = corner(i);
    var v = make_varying(s, view.centre + c * view.half_px / view.px_per_m, s.size);
    v.clip = vec4<f32>(c, 0.0, 1.0);
    return v;
}

// Distance (px) from coordinate `x` (m) to the nearest multiple of `step` (m).
fn to_line(x: f32, step: f32) -> f32 {
    return abs(fract(x / step + 0.5) - 0.5) * step * view.px_per_m;
}

@fragment
fn fs_grid(v: Varying) -> @location(0) vec4<f32> {
    let step = v.size.x;
    let w = v.outline;
    let minor = min(to_line(v.world.x, step), to_line(v.world.y, step));
    let major = min(to_line(v.world.x, 5.0 * step), to_line(v.world.y, 5.0 * step));
    let axis = min(abs(v.world.x), abs(v.world.y)) * view.px_per_m;
    // Lines closer than 4 px fade out rather than fill the view.
    let fade = clamp((step * view.px_per_m - 4.0) / 6.0, 0.0, 1.0);
    var c = v.fill.rgb;
    c = mix(c, v.stroke.rgb, clamp(0.5 * w + 0.5 - minor, 0.0, 1.0) * fade);
    c = mix(c, v.stroke.rgb * 1.5, clamp(0.5 * w + 0.5 - major, 0.0, 1.0));
    c = mix(c, v.stroke.rgb * 2.2, clamp(0.5 * w + 0.5 - axis, 0.0, 1.0));
    return output(vec4<f32>(c, 1.0));
}
