// Instanced quads: discs in world units (shape 0), rectangles in target pixels (shape 1) and
// arrows (shape 2): centred on a world point, `half` the arrow's half-vector in pixels (y up),
// drawn as a shaft and a head in the quad's own frame (x along the arrow, y across).

struct View {
    // world (m) -> NDC: ndc = p * world_scale + world_offset
    world_scale: vec2<f32>,
    world_offset: vec2<f32>,
    // target pixels (y down) -> NDC
    px_scale: vec2<f32>,
    px_offset: vec2<f32>,
    // smallest disc radius drawn (pixels), so far-zoomed particles stay visible
    min_radius_px: f32,
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
};

@group(0) @binding(0) var<uniform> view: View;

struct Out {
    @builtin(position) pos: vec4<f32>,
    @location(0) corner: vec2<f32>,
    @location(1) colour: vec4<f32>,
    @location(2) @interpolate(flat) shape: u32,
};

@vertex
fn vs(
    @builtin(vertex_index) vi: u32,
    @location(0) centre: vec2<f32>,
    @location(1) half: vec2<f32>,
    @location(2) colour: vec4<f32>,
    @location(3) shape: u32,
) -> Out {
    var corners = array<vec2<f32>, 6>(
        vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(1.0, 1.0),
        vec2(-1.0, -1.0), vec2(1.0, 1.0), vec2(-1.0, 1.0),
    );
    let c = corners[vi];
    var o: Out;
    if shape == 0u {
        let px_per_m = abs(view.world_scale / view.px_scale);
        let r = max(half, vec2(view.min_radius_px) / px_per_m);
        o.pos = vec4((centre + c * r) * view.world_scale + view.world_offset, 0.0, 1.0);
    } else if shape == 2u {
        // Across: a third of the half-length, at least 2 px (a short arrow stays a visible dash).
        let len = length(half);
        let along = half / max(len, 1e-6);
        let across = vec2(-along.y, along.x) * max(0.33 * len, 2.0);
        let offset_px = c.x * half + c.y * across;
        let ndc = centre * view.world_scale + view.world_offset + offset_px * abs(view.px_scale);
        o.pos = vec4(ndc, 0.0, 1.0);
    } else {
        o.pos = vec4((centre + c * half) * view.px_scale + view.px_offset, 0.0, 1.0);
    }
    o.corner = c;
    o.colour = colour;
    o.shape = shape;
    return o;
}

@fragment
fn fs(i: Out) -> @location(0) vec4<f32> {
    if i.shape == 0u && dot(i.corner, i.corner) > 1.0 {
        discard;
    }
    if i.shape == 2u {
        // A shaft (a fifth of the width) up to 0.2 of the length from the tip, a head after it.
        let x = i.corner.x;
        let y = abs(i.corner.y);
        let shaft = x <= 0.2 && y <= 0.2;
        let head = x > 0.2 && y <= (1.0 - x) / 0.8;
        if !(shaft || head) {
            discard;
        }
    }
    return i.colour;
}
