//! The rasteriser: camera-frame quads to a grey canvas, z-buffered, with perspective-correct
//! face coordinates for the procedural materials (markers, painted spots) and an id buffer for
//! what is visible.

use geom::nalgebra::Vector3;

/// What a quad looks like at face coordinates (s, t) in [0, 1]² (s to the right, t down as
/// printed), before lighting.
#[derive(Debug, Clone)]
pub(crate) enum Material {
    /// One albedo everywhere.
    Flat(f64),
    /// A printed marker: a white label with the marker's cells (black border included) centred
    /// in it, `margin` of the label's side white on each side.
    Marker {
        /// (n + 2)² cells row-major, `true` white; the border cells are black.
        cells: Vec<bool>,
        side: usize,
        margin: f64,
    },
    /// The table top, (s, t) in world metres: grey, with painted square outlines.
    Table {
        albedo: f64,
        paint: f64,
        /// Per painted square: centre x, y, cos and sin of its yaw, half sizes, line width.
        squares: Vec<[f64; 7]>,
    },
}

const WHITE: f64 = 0.92;
const BLACK: f64 = 0.06;

impl Material {
    fn albedo(&self, s: f64, t: f64) -> f64 {
        match self {
            Material::Flat(a) => *a,
            Material::Marker {
                cells,
                side,
                margin,
            } => {
                let inner = 1.0 - 2.0 * margin;
                let u = (s - margin) / inner;
                let v = (t - margin) / inner;
                if !(0.0..1.0).contains(&u) || !(0.0..1.0).contains(&v) {
                    return WHITE;
                }
                let n = *side as f64;
                let col = ((u * n) as usize).min(side - 1);
                let row = ((v * n) as usize).min(side - 1);
                if cells[row * side + col] {
                    WHITE
                } else {
                    BLACK
                }
            }
            Material::Table {
                albedo,
                paint,
                squares,
            } => {
                for &[cx, cy, c, sn, hx, hy, w] in squares {
                    let (dx, dy) = (s - cx, t - cy);
                    let x = (c * dx + sn * dy).abs();
                    let y = (-sn * dx + c * dy).abs();
                    let inside = x <= hx && y <= hy;
                    if inside && (x >= hx - w || y >= hy - w) {
                        return *paint;
                    }
                }
                *albedo
            }
        }
    }
}

/// A planar quad in the camera's optical frame (z along the view), corners in order.
#[derive(Debug, Clone)]
pub(crate) struct Quad {
    pub corners: [Vector3<f64>; 4],
    /// Face coordinates of the corners.
    pub st: [[f64; 2]; 4],
    pub material: usize,
    /// Lambert factor of the face (ambient + diffuse).
    pub light: f64,
    /// Id-buffer tag (0: untracked).
    pub tag: u16,
}

/// A pinhole projection onto a canvas: u = fx·x/z + cx, v = fy·y/z + cy (pixel centres at
/// integers, as OpenCV).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pinhole {
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
}

/// One pass's buffers.
pub(crate) struct Canvas {
    pub width: usize,
    pub height: usize,
    depth: Vec<f32>,
    pub value: Vec<f32>,
    pub tag: Vec<u16>,
}

/// Nearest depth drawn: closer geometry is culled (the camera is never that close to anything).
const NEAR_M: f64 = 0.01;

impl Canvas {
    pub fn new(width: usize, height: usize, background: f32) -> Canvas {
        Canvas {
            width,
            height,
            depth: vec![0.0; width * height],
            value: vec![background; width * height],
            tag: vec![0; width * height],
        }
    }

    /// Draws `quad` sampled at pixel + `offset` (sub-pixel, for anti-aliasing).
    pub fn draw(&mut self, quad: &Quad, materials: &[Material], lens: &Pinhole, offset: [f64; 2]) {
        let Some(v) = screen(quad, lens, offset) else {
            return;
        };
        let m = &materials[quad.material];
        let (w, h) = (self.width, self.height);
        for (a, b, c) in [(&v[0], &v[1], &v[2]), (&v[0], &v[2], &v[3])] {
            scan(w, h, a, b, c, |i, w0, w1, w2| {
                let iz = w0 * a[2] + w1 * b[2] + w2 * c[2];
                if iz as f32 > self.depth[i] {
                    let s = (w0 * a[3] + w1 * b[3] + w2 * c[3]) / iz;
                    let t = (w0 * a[4] + w1 * b[4] + w2 * c[4]) / iz;
                    self.depth[i] = iz as f32;
                    self.value[i] = (m.albedo(s, t) * quad.light) as f32;
                    self.tag[i] = quad.tag;
                }
            });
        }
    }

    /// The pixels `quads` cover on this canvas with nothing in front of them (what
    /// [`Canvas::draw`] at offset 0 would tag, were they alone).
    pub fn coverage(&self, quads: &[&Quad], lens: &Pinhole) -> usize {
        let mut covered = std::collections::BTreeSet::new();
        for quad in quads {
            let Some(v) = screen(quad, lens, [0.0, 0.0]) else {
                continue;
            };
            for (a, b, c) in [(&v[0], &v[1], &v[2]), (&v[0], &v[2], &v[3])] {
                scan(self.width, self.height, a, b, c, |i, _, _, _| {
                    covered.insert(i);
                });
            }
        }
        covered.len()
    }
}

/// Screen x, y, 1/z, s/z, t/z of a quad's corners; `None` when a corner is too near.
fn screen(quad: &Quad, lens: &Pinhole, offset: [f64; 2]) -> Option<[[f64; 5]; 4]> {
    if quad.corners.iter().any(|c| c.z < NEAR_M) {
        return None;
    }
    let mut out = [[0.0; 5]; 4];
    for ((o, c), st) in out.iter_mut().zip(&quad.corners).zip(&quad.st) {
        let iz = 1.0 / c.z;
        *o = [
            lens.fx * c.x * iz + lens.cx - offset[0],
            lens.fy * c.y * iz + lens.cy - offset[1],
            iz,
            st[0] * iz,
            st[1] * iz,
        ];
    }
    Some(out)
}

/// Calls `f(index, w0, w1, w2)` (barycentric weights) for every pixel centre inside the
/// triangle, either winding.
fn scan(
    width: usize,
    height: usize,
    a: &[f64; 5],
    b: &[f64; 5],
    c: &[f64; 5],
    mut f: impl FnMut(usize, f64, f64, f64),
) {
    let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if area.abs() < 1e-12 {
        return;
    }
    let min_x = a[0].min(b[0]).min(c[0]).ceil().max(0.0);
    let max_x = a[0].max(b[0]).max(c[0]).floor().min(width as f64 - 1.0);
    let min_y = a[1].min(b[1]).min(c[1]).ceil().max(0.0);
    let max_y = a[1].max(b[1]).max(c[1]).floor().min(height as f64 - 1.0);
    if min_x > max_x || min_y > max_y {
        return;
    }
    let inv = 1.0 / area;
    let edge = |p: &[f64; 5], r: &[f64; 5], x: f64, y: f64| {
        ((r[0] - p[0]) * (y - p[1]) - (r[1] - p[1]) * (x - p[0])) * inv
    };
    // Barycentric weights are affine in x: step them along each row.
    let (dw0, dw1, dw2) = (
        -(c[1] - b[1]) * inv,
        -(a[1] - c[1]) * inv,
        -(b[1] - a[1]) * inv,
    );
    for y in (min_y as usize)..=(max_y as usize) {
        let yf = y as f64;
        let mut w0 = edge(b, c, min_x, yf);
        let mut w1 = edge(c, a, min_x, yf);
        let mut w2 = edge(a, b, min_x, yf);
        let row = y * width;
        for x in (min_x as usize)..=(max_x as usize) {
            if w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0 {
                f(row + x, w0, w1, w2);
            }
            w0 += dw0;
            w1 += dw1;
            w2 += dw2;
        }
    }
}

/// The cells of a marker with its black border: (n + 2)² row-major, `true` white.
pub(crate) fn bordered(interior: &[bool], n: usize) -> Vec<bool> {
    let side = n + 2;
    (0..side * side)
        .map(|i| {
            let (r, c) = (i / side, i % side);
            r > 0 && c > 0 && r <= n && c <= n && interior[(r - 1) * n + (c - 1)]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quad_covers_the_pixels_inside_it_and_the_nearer_one_wins() {
        let lens = Pinhole {
            fx: 100.0,
            fy: 100.0,
            cx: 10.0,
            cy: 10.0,
        };
        let materials = [Material::Flat(0.5), Material::Flat(1.0)];
        let square = |half: f64, z: f64, material: usize, tag: u16| Quad {
            corners: [
                Vector3::new(-half, -half, z),
                Vector3::new(half, -half, z),
                Vector3::new(half, half, z),
                Vector3::new(-half, half, z),
            ],
            st: [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            material,
            light: 1.0,
            tag,
        };
        let mut canvas = Canvas::new(21, 21, 0.0);
        // 0.05 m at 1 m: 5 px either side of the centre; a nearer, smaller one drawn first.
        canvas.draw(&square(0.01, 0.5, 1, 2), &materials, &lens, [0.0, 0.0]);
        canvas.draw(&square(0.05, 1.0, 0, 1), &materials, &lens, [0.0, 0.0]);
        let at = |x: usize, y: usize| (canvas.value[y * 21 + x], canvas.tag[y * 21 + x]);
        assert_eq!(at(10, 10), (1.0, 2));
        assert_eq!(at(14, 10), (0.5, 1));
        assert_eq!(at(16, 10), (0.0, 0));
        assert_eq!(at(10, 4), (0.0, 0));
    }

    #[test]
    fn a_marker_reads_its_cells_row_major_with_a_black_border_and_white_margin() {
        let cells = bordered(&[true, false, false, true], 2);
        let m = Material::Marker {
            cells,
            side: 4,
            margin: 0.1,
        };
        // Label 1.0 wide, marker from 0.1 to 0.9, cells 0.2 each.
        assert_eq!(m.albedo(0.05, 0.5), WHITE);
        assert_eq!(m.albedo(0.15, 0.5), BLACK);
        assert_eq!(m.albedo(0.4, 0.4), WHITE, "interior (0, 0) is white");
        assert_eq!(m.albedo(0.6, 0.4), BLACK, "interior (0, 1) is black");
        assert_eq!(m.albedo(0.4, 0.6), BLACK, "interior (1, 0) is black");
    }
}
