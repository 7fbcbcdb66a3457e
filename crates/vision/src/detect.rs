//! The marker detector: adaptive threshold, outer contours, quads, perspective sampling of the
//! cells, decoding in four rotations with Hamming correction, sub-pixel corners by edge fitting.
//!
//! The steps follow OpenCV's ArUco detector (its default window sizes, constant, perimeter and
//! border limits) so both find the same candidates; the corners are refined by fitting a line
//! to each side's sub-pixel gradient peaks and intersecting neighbours, which holds under blur.

use crate::dictionary::Dictionary;
use crate::homography::{apply, homography};
use crate::image::GreyImage;

/// One decoded marker.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// The marker's id in its dictionary.
    pub id: u32,
    /// Corners in pixels, OpenCV's order: top-left, top-right, bottom-right, bottom-left of the
    /// marker as printed.
    pub corners: [[f64; 2]; 4],
    /// Bits corrected to match the dictionary's code.
    pub hamming: u32,
}

/// Adaptive-threshold windows (pixels) and constant: OpenCV's defaults (3 to 23 by 10, C = 7).
const WINDOWS: [usize; 3] = [3, 13, 23];
const THRESHOLD_C: u64 = 7;
/// Contour length limits as fractions of the image's larger side (OpenCV: 0.03 and 4).
const MIN_PERIMETER_RATE: f64 = 0.03;
const MAX_PERIMETER_RATE: f64 = 4.0;
/// Douglas–Peucker tolerance as a fraction of the contour's length (OpenCV: 0.03).
const POLYGON_ACCURACY_RATE: f64 = 0.03;
/// Shortest side as a fraction of the perimeter (OpenCV's minCornerDistanceRate 0.05).
const MIN_CORNER_DISTANCE_RATE: f64 = 0.05;
/// Corners must be at least this far inside the image (OpenCV: 3 px).
const MIN_DISTANCE_TO_BORDER: f64 = 3.0;
/// Border cells that may read white, as a fraction of the code's cells (OpenCV: 0.35).
const MAX_BORDER_ERROR_RATE: f64 = 0.35;
/// The share of the dictionary's correction budget used (OpenCV's errorCorrectionRate 0.6:
/// 4x4_50 corrects 0 bits, 5x5_100 1, 6x6_250 and 36h11 3); the full budget lets noise through.
const ERROR_CORRECTION_RATE: f64 = 0.6;
/// A candidate whose cell means vary less than this (grey levels) is blank (OpenCV: 5).
const MIN_CELL_STDDEV: f64 = 5.0;

/// Every marker of `dictionary` in the image, sorted by id then by position.
pub fn detect(image: &GreyImage, dictionary: Dictionary) -> Vec<Detection> {
    if image.width < 8 || image.height < 8 {
        return Vec::new();
    }
    let integral = Integral::new(image);
    let side = image.width.max(image.height) as f64;
    let min_perimeter = (MIN_PERIMETER_RATE * side).max(16.0);
    let max_perimeter = MAX_PERIMETER_RATE * side;
    let mut found: Vec<(Detection, f64)> = Vec::new();
    let mut mask = vec![0u8; image.pixels.len()];
    let mut columns = Vec::with_capacity(image.width + 1);
    for window in WINDOWS {
        integral.threshold(image, window, &mut mask, &mut columns);
        for contour in outer_contours(&mask, image.width, image.height, min_perimeter) {
            let perimeter = contour.len() as f64;
            if perimeter > max_perimeter {
                continue;
            }
            let Some(quad) = quad_of(&contour, image, perimeter) else {
                continue;
            };
            if let Some(detection) = decode_candidate(image, dictionary, &quad, &found) {
                found.push((detection, perimeter));
            }
        }
    }
    deduplicate(found)
}

/// Keeps one detection per marker: the candidates of one marker from several windows (its
/// outer and inner band) agree on id and overlap.
fn deduplicate(mut found: Vec<(Detection, f64)>) -> Vec<Detection> {
    found.sort_by(|(a, pa), (b, pb)| {
        a.id.cmp(&b.id)
            .then(a.hamming.cmp(&b.hamming))
            .then(pb.total_cmp(pa))
            .then(centre(a)[1].total_cmp(&centre(b)[1]))
            .then(centre(a)[0].total_cmp(&centre(b)[0]))
    });
    let mut kept: Vec<Detection> = Vec::new();
    for (detection, _) in found {
        let c = centre(&detection);
        let duplicate = kept.iter().any(|k| {
            k.id == detection.id && {
                let d = centre(k);
                let reach = 0.5 * shortest_side(k).min(shortest_side(&detection));
                (d[0] - c[0]).hypot(d[1] - c[1]) < reach
            }
        });
        if !duplicate {
            kept.push(detection);
        }
    }
    kept.sort_by(|a, b| {
        a.id.cmp(&b.id)
            .then(centre(a)[1].total_cmp(&centre(b)[1]))
            .then(centre(a)[0].total_cmp(&centre(b)[0]))
    });
    kept
}

fn centre(d: &Detection) -> [f64; 2] {
    quad_centre(&d.corners)
}

fn quad_centre(corners: &[[f64; 2]; 4]) -> [f64; 2] {
    let sum = corners
        .iter()
        .fold([0.0, 0.0], |s, c| [s[0] + c[0], s[1] + c[1]]);
    [sum[0] / 4.0, sum[1] / 4.0]
}

fn shortest_side(d: &Detection) -> f64 {
    quad_shortest_side(&d.corners)
}

fn quad_shortest_side(corners: &[[f64; 2]; 4]) -> f64 {
    (0..4)
        .map(|i| distance(corners[i], corners[(i + 1) % 4]))
        .fold(f64::INFINITY, f64::min)
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The summed-area table of an image, for box means in constant time. Sums are kept modulo
/// 2^32: a box's sum (at most 255 × the pixel count) fits, so wrapping differences are exact.
struct Integral {
    width: usize,
    height: usize,
    sums: Vec<u32>,
}

impl Integral {
    fn new(image: &GreyImage) -> Integral {
        let (width, height) = (image.width, image.height);
        let stride = width + 1;
        let mut sums = vec![0u32; stride * (height + 1)];
        for (y, row) in image.pixels.chunks_exact(width).enumerate() {
            let (above, below) = sums.split_at_mut((y + 1) * stride);
            let above = &above[y * stride..];
            let below = &mut below[..stride];
            let mut running = 0u32;
            for ((b, a), &p) in below[1..].iter_mut().zip(&above[1..]).zip(row) {
                running = running.wrapping_add(u32::from(p));
                *b = a.wrapping_add(running);
            }
        }
        Integral {
            width,
            height,
            sums,
        }
    }

    /// `mask[i]` = 1 where the pixel is darker than its window's mean less C (OpenCV's
    /// inverted mean threshold; the window is cut at the image's edge), else 0.
    ///
    /// Per row, the column sums of the window's rows are differenced once, so each pixel costs
    /// one subtraction and one compare in `u32` (a box's sum fits, and so does (255 + C) times
    /// the largest window's area); the interior columns, whose window is whole, run without
    /// per-pixel bounds and vectorise.
    fn threshold(&self, image: &GreyImage, window: usize, mask: &mut [u8], columns: &mut Vec<u32>) {
        let half = window / 2;
        let (width, height) = (self.width, self.height);
        let stride = width + 1;
        let c = THRESHOLD_C as u32;
        for y in 0..height {
            let (y0, y1) = (y.saturating_sub(half), (y + half + 1).min(height));
            let top = &self.sums[y0 * stride..(y0 + 1) * stride];
            let bottom = &self.sums[y1 * stride..(y1 + 1) * stride];
            let rows = (y1 - y0) as u32;
            columns.clear();
            columns.extend(bottom.iter().zip(top).map(|(b, t)| b.wrapping_sub(*t)));
            let pixels = &image.pixels[y * width..(y + 1) * width];
            let out = &mut mask[y * width..(y + 1) * width];
            let edge = |x: usize| {
                let (x0, x1) = (x.saturating_sub(half), (x + half + 1).min(width));
                let sum = columns[x1].wrapping_sub(columns[x0]);
                let area = rows * (x1 - x0) as u32;
                u8::from((u32::from(pixels[x]) + c) * area <= sum)
            };
            if width <= 2 * half + 1 {
                for (x, o) in out.iter_mut().enumerate() {
                    *o = edge(x);
                }
                continue;
            }
            // In f32, exactly: every operand and product is an integer below 2^24, and
            // x86-64's baseline SIMD (SSE2) multiplies f32 lanes but not u32 ones.
            let area = (rows * window as u32) as f32;
            let cf = c as f32;
            let interior = half..width - half;
            let lower = &columns[..width - 2 * half];
            let upper = &columns[window..];
            for (((o, &p), &lo), &hi) in out[interior.clone()]
                .iter_mut()
                .zip(&pixels[interior])
                .zip(lower)
                .zip(upper)
            {
                let sum = hi.wrapping_sub(lo) as i32 as f32;
                *o = u8::from((f32::from(p) + cf) * area <= sum);
            }
            for x in (0..half).chain(width - half..width) {
                out[x] = edge(x);
            }
        }
    }
}

/// The 8 neighbours clockwise on screen (y down) from east.
const NEIGHBOURS: [(isize, isize); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

fn direction_of(dx: isize, dy: isize) -> usize {
    NEIGHBOURS.iter().position(|&d| d == (dx, dy)).unwrap_or(4)
}

/// The outer boundary of every 8-connected component of the mask whose bounding box could hold
/// a contour of `min_perimeter` pixels, each traced clockwise from its first pixel in raster order.
///
/// Components are found on runs of dark pixels joined by union–find (work grows with the runs,
/// not the pixels); only the boundaries of large enough components are walked.
fn outer_contours(
    mask: &[u8],
    width: usize,
    height: usize,
    min_perimeter: f64,
) -> Vec<Vec<(usize, usize)>> {
    // Runs in raster order: (y, x0, x1) with x1 exclusive.
    let mut runs: Vec<(u32, u32, u32)> = Vec::new();
    let mut row_start = Vec::with_capacity(height + 1);
    for y in 0..height {
        row_start.push(runs.len());
        let row = &mask[y * width..(y + 1) * width];
        let mut x = 0;
        while x < width {
            // Eight background pixels at a time: most of a frame is background.
            if x + 8 <= width {
                let chunk: [u8; 8] = row[x..x + 8].try_into().unwrap_or([1; 8]);
                if u64::from_ne_bytes(chunk) == 0 {
                    x += 8;
                    continue;
                }
            }
            if row[x] != 0 {
                let x0 = x;
                while x < width && row[x] != 0 {
                    x += 1;
                }
                runs.push((y as u32, x0 as u32, x as u32));
            } else {
                x += 1;
            }
        }
    }
    row_start.push(runs.len());
    let mut parent: Vec<u32> = (0..runs.len() as u32).collect();
    fn find(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            let grand = parent[parent[i as usize] as usize];
            parent[i as usize] = grand;
            i = grand;
        }
        i
    }
    for y in 1..height {
        let (mut a, a_end) = (row_start[y - 1], row_start[y]);
        let (mut b, b_end) = (row_start[y], row_start[y + 1]);
        while a < a_end && b < b_end {
            let (_, ax0, ax1) = runs[a];
            let (_, bx0, bx1) = runs[b];
            // 8-connected: the runs overlap once each is widened by a pixel.
            if ax0 <= bx1 && bx0 <= ax1 {
                let (ra, rb) = (find(&mut parent, a as u32), find(&mut parent, b as u32));
                // The root is the earlier run, so each component's root is its first run.
                if ra != rb {
                    let (low, high) = (ra.min(rb), ra.max(rb));
                    parent[high as usize] = low;
                }
            }
            if ax1 < bx1 {
                a += 1;
            } else {
                b += 1;
            }
        }
    }
    // Bounding boxes per root: (min_x, max_x, max_y).
    let mut boxes: Vec<(u32, u32, u32)> = runs.iter().map(|&(y, x0, x1)| (x0, x1 - 1, y)).collect();
    for (i, &(y, x0, x1)) in runs.iter().enumerate() {
        let root = find(&mut parent, i as u32) as usize;
        if root != i {
            let b = &mut boxes[root];
            b.0 = b.0.min(x0);
            b.1 = b.1.max(x1 - 1);
            b.2 = b.2.max(y);
        }
    }
    let min_extent = (min_perimeter / 4.0).floor() as u32;
    let mut contours = Vec::new();
    for (i, (&(y, x0, _), &(min_x, max_x, max_y))) in runs.iter().zip(&boxes).enumerate() {
        if parent[i] as usize != i {
            continue;
        }
        if max_x - min_x < min_extent && max_y - y < min_extent {
            continue;
        }
        let contour = trace(mask, width, height, x0 as usize, y as usize);
        if contour.len() as f64 >= min_perimeter {
            contours.push(contour);
        }
    }
    contours
}

/// Moore-neighbour tracing from a component's first raster pixel (its west neighbour is
/// background), stopping when the first step repeats.
fn trace(mask: &[u8], width: usize, height: usize, x: usize, y: usize) -> Vec<(usize, usize)> {
    let inside = |x: isize, y: isize| {
        x >= 0
            && y >= 0
            && x < width as isize
            && y < height as isize
            && mask[y as usize * width + x as usize] != 0
    };
    let start = (x as isize, y as isize);
    let mut contour = vec![(x, y)];
    let mut point = start;
    let mut back = 4; // west: background
    let mut first_step: Option<(isize, isize)> = None;
    let limit = 4 * mask.len().min(1 << 24);
    for _ in 0..limit {
        let mut next = None;
        for k in 1..=8 {
            let d = (back + k) % 8;
            let candidate = (point.0 + NEIGHBOURS[d].0, point.1 + NEIGHBOURS[d].1);
            if inside(candidate.0, candidate.1) {
                let previous = NEIGHBOURS[(back + k - 1) % 8];
                let b = (point.0 + previous.0, point.1 + previous.1);
                next = Some((
                    candidate,
                    direction_of(b.0 - candidate.0, b.1 - candidate.1),
                ));
                break;
            }
        }
        let Some((candidate, new_back)) = next else {
            break; // an isolated pixel
        };
        if point == start {
            match first_step {
                None => first_step = Some(candidate),
                Some(step) if step == candidate => break,
                Some(_) => {}
            }
        }
        point = candidate;
        back = new_back;
        contour.push((point.0 as usize, point.1 as usize));
    }
    // The walk ends back on the start pixel, already the first point.
    if contour.len() > 1 && contour.last() == contour.first() {
        contour.pop();
    }
    contour
}

/// The contour as a convex quad, clockwise on screen, if it is one (OpenCV's candidate tests).
fn quad_of(contour: &[(usize, usize)], image: &GreyImage, perimeter: f64) -> Option<[[f64; 2]; 4]> {
    let points: Vec<[f64; 2]> = contour.iter().map(|&(x, y)| [x as f64, y as f64]).collect();
    let polygon = approximate_closed(&points, POLYGON_ACCURACY_RATE * perimeter);
    if polygon.len() != 4 {
        return None;
    }
    let mut quad = [polygon[0], polygon[1], polygon[2], polygon[3]];
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let turns: Vec<f64> = (0..4)
        .map(|i| cross(quad[i], quad[(i + 1) % 4], quad[(i + 2) % 4]))
        .collect();
    let convex = turns.iter().all(|&t| t > 0.0) || turns.iter().all(|&t| t < 0.0);
    if !convex {
        return None;
    }
    if turns[0] < 0.0 {
        quad.swap(1, 3);
    }
    let min_side = (MIN_CORNER_DISTANCE_RATE * perimeter).max(2.0);
    if (0..4).any(|i| distance(quad[i], quad[(i + 1) % 4]) < min_side) {
        return None;
    }
    let (w, h) = ((image.width - 1) as f64, (image.height - 1) as f64);
    let margin = MIN_DISTANCE_TO_BORDER;
    if quad
        .iter()
        .any(|c| c[0] < margin || c[1] < margin || c[0] > w - margin || c[1] > h - margin)
    {
        return None;
    }
    Some(quad)
}

/// Douglas–Peucker on a closed curve, split at two far-apart points.
fn approximate_closed(points: &[[f64; 2]], epsilon: f64) -> Vec<[f64; 2]> {
    let n = points.len();
    if n < 4 {
        return points.to_vec();
    }
    let farthest_from = |from: [f64; 2]| {
        (0..n)
            .max_by(|&a, &b| distance(points[a], from).total_cmp(&distance(points[b], from)))
            .unwrap_or(0)
    };
    let a = farthest_from(points[0]);
    let b = farthest_from(points[a]);
    let (a, b) = (a.min(b), a.max(b));
    if a == b {
        return vec![points[a]];
    }
    let first: Vec<[f64; 2]> = points[a..=b].to_vec();
    let second: Vec<[f64; 2]> = points[b..].iter().chain(&points[..=a]).copied().collect();
    let mut result = Vec::new();
    douglas_peucker(&first, epsilon, &mut result);
    douglas_peucker(&second, epsilon, &mut result);
    result
}

/// Appends the simplified open chain without its last point.
fn douglas_peucker(chain: &[[f64; 2]], epsilon: f64, out: &mut Vec<[f64; 2]>) {
    let (first, last) = (chain[0], chain[chain.len() - 1]);
    let (dx, dy) = (last[0] - first[0], last[1] - first[1]);
    let length = dx.hypot(dy);
    let mut worst = (0, 0.0);
    for (i, p) in chain.iter().enumerate().take(chain.len() - 1).skip(1) {
        let d = if length > 0.0 {
            ((p[0] - first[0]) * dy - (p[1] - first[1]) * dx).abs() / length
        } else {
            distance(*p, first)
        };
        if d > worst.1 {
            worst = (i, d);
        }
    }
    if worst.1 > epsilon {
        douglas_peucker(&chain[..=worst.0], epsilon, out);
        douglas_peucker(&chain[worst.0..], epsilon, out);
    } else {
        out.push(first);
    }
}

/// Decodes a candidate quad; on a match refines its corners and checks the code again there.
/// A marker already found by an earlier window with no more corrected bits is not refined
/// again (the windows see each marker up to three times; refinement is most of the cost).
fn decode_candidate(
    image: &GreyImage,
    dictionary: Dictionary,
    quad: &[[f64; 2]; 4],
    found: &[(Detection, f64)],
) -> Option<Detection> {
    let (id, hamming, rotation) = read_code(image, dictionary, quad)?;
    let c = quad_centre(quad);
    let side = quad_shortest_side(quad);
    let seen = found.iter().any(|(k, _)| {
        k.id == id && k.hamming <= hamming && {
            let d = centre(k);
            (d[0] - c[0]).hypot(d[1] - c[1]) < 0.5 * shortest_side(k).min(side)
        }
    });
    if seen {
        return None;
    }
    let refined = refine_corners(image, quad, dictionary.size() + 2).unwrap_or(*quad);
    let (id, hamming, rotation) = match read_code(image, dictionary, &refined) {
        Some(code) if code.0 == id => code,
        _ => (id, hamming, rotation),
    };
    let corners = std::array::from_fn(|i| refined[(i + rotation) % 4]);
    Some(Detection {
        id,
        corners,
        hamming,
    })
}

/// The marker's (id, corrected bits, index of the quad corner that is its top-left).
fn read_code(
    image: &GreyImage,
    dictionary: Dictionary,
    quad: &[[f64; 2]; 4],
) -> Option<(u32, u32, usize)> {
    let n = dictionary.size();
    let m = n + 2;
    let unit = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let h = homography(&unit, quad)?;
    let mut means = vec![0.0; m * m];
    for r in 0..m {
        for c in 0..m {
            let mut sum = 0.0;
            for i in -1..=1 {
                for j in -1..=1 {
                    let u = (c as f64 + 0.5 + 0.25 * f64::from(j)) / m as f64;
                    let v = (r as f64 + 0.5 + 0.25 * f64::from(i)) / m as f64;
                    let [x, y] = apply(&h, u, v);
                    sum += image.sample(x, y);
                }
            }
            means[r * m + c] = sum / 9.0;
        }
    }
    let mean = means.iter().sum::<f64>() / means.len() as f64;
    let variance = means.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / means.len() as f64;
    if variance.sqrt() < MIN_CELL_STDDEV {
        return None;
    }
    let threshold = otsu(&means);
    let border_errors = (0..m * m)
        .filter(|&i| {
            let (r, c) = (i / m, i % m);
            (r == 0 || c == 0 || r == m - 1 || c == m - 1) && means[i] > threshold
        })
        .count();
    if border_errors as f64 > (n * n) as f64 * MAX_BORDER_ERROR_RATE {
        return None;
    }
    let mut grid: Vec<bool> = (0..n * n)
        .map(|i| means[(i / n + 1) * m + i % n + 1] > threshold)
        .collect();
    let mut best: Option<(u32, u32, usize)> = None;
    for rotation in 0..4 {
        let code = grid
            .iter()
            .fold(0u64, |code, &white| code << 1 | u64::from(white));
        for (id, &candidate) in dictionary.codes().iter().enumerate() {
            let distance = (code ^ candidate).count_ones();
            if best.is_none_or(|(_, d, _)| distance < d) {
                best = Some((id as u32, distance, rotation));
            }
        }
        // The grid read with the next corner as top-left: cell (r, c) is this grid's (c, n-1-r).
        grid = (0..n * n)
            .map(|i| grid[(i % n) * n + (n - 1 - i / n)])
            .collect();
    }
    best.filter(|&(_, d, _)| d <= correctable_bits(dictionary))
}

/// Bits a detection may correct: OpenCV's share of the dictionary's budget, rounded down.
pub fn correctable_bits(dictionary: Dictionary) -> u32 {
    (f64::from(dictionary.max_correction_bits()) * ERROR_CORRECTION_RATE) as u32
}

/// Otsu's threshold of a few values: the cut maximising the between-class variance.
fn otsu(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let total: f64 = sorted.iter().sum();
    let n = sorted.len() as f64;
    let mut best = (f64::NEG_INFINITY, sorted[0]);
    let mut below = 0.0;
    for i in 0..sorted.len() - 1 {
        below += sorted[i];
        let k = (i + 1) as f64;
        let (mean0, mean1) = (below / k, (total - below) / (n - k));
        let score = k * (n - k) * (mean0 - mean1).powi(2);
        if score > best.0 {
            best = (score, 0.5 * (sorted[i] + sorted[i + 1]));
        }
    }
    best.1
}

/// Each side's line fitted to sub-pixel gradient peaks across it; corners where neighbouring
/// lines meet. `None` when a side has too few edge points or lines are parallel.
fn refine_corners(image: &GreyImage, quad: &[[f64; 2]; 4], cells: usize) -> Option<[[f64; 2]; 4]> {
    let mut lines = [([0.0; 2], [0.0; 2]); 4];
    for (i, line) in lines.iter_mut().enumerate() {
        let (a, b) = (quad[i], quad[(i + 1) % 4]);
        // Search across the edge at most half a cell inward, so the next cell stays out.
        let radius = (0.5 * distance(a, b) / cells as f64).clamp(1.5, 3.0);
        *line = fit_side(image, a, b, radius)?;
    }
    let mut corners = [[0.0; 2]; 4];
    for i in 0..4 {
        let corner = intersect(lines[(i + 3) % 4], lines[i])?;
        if distance(corner, quad[i]) > 4.0 {
            return None;
        }
        corners[i] = corner;
    }
    Some(corners)
}

/// A line `(point, unit direction)` through the edge between `a` and `b` (dark inside the
/// clockwise quad, bright outside): at each sample across it, the gradient's peak finds the
/// edge and the crossing of the middle grey between the dark and bright sides places it (a
/// sharp edge's bilinear profile has a flat-topped gradient, its mid crossing is exact).
fn fit_side(
    image: &GreyImage,
    a: [f64; 2],
    b: [f64; 2],
    radius: f64,
) -> Option<([f64; 2], [f64; 2])> {
    let length = distance(a, b);
    let direction = [(b[0] - a[0]) / length, (b[1] - a[1]) / length];
    let outward = [direction[1], -direction[0]];
    let samples = (length as usize).clamp(8, 64);
    const STEP: f64 = 0.25;
    let steps = (2.0 * radius / STEP) as usize + 1;
    let mut profile = vec![0.0; steps];
    let mut points: Vec<([f64; 2], f64)> = Vec::with_capacity(samples);
    for s in 0..samples {
        // The middle 80 %: the ends bend into the neighbouring sides.
        let t = 0.1 + 0.8 * (s as f64 + 0.5) / samples as f64;
        let m = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        for (k, value) in profile.iter_mut().enumerate() {
            let offset = -radius + k as f64 * STEP;
            *value = image.sample(m[0] + offset * outward[0], m[1] + offset * outward[1]);
        }
        let gradient: Vec<f64> = (1..steps - 1)
            .map(|k| (profile[k + 1] - profile[k - 1]) / (2.0 * STEP))
            .collect();
        let Some((peak, &g)) = gradient
            .iter()
            .enumerate()
            .max_by(|x, y| x.1.total_cmp(y.1))
        else {
            continue;
        };
        if g < 4.0 || peak == 0 || peak == gradient.len() - 1 {
            continue;
        }
        let centre = peak + 1;
        let dark = profile[..=centre]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let bright = profile[centre..]
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let middle = 0.5 * (dark + bright);
        // The crossing nearest the peak, walking out from it.
        let crossing = (0..steps - 1)
            .filter(|&k| {
                (profile[k] - middle) * (profile[k + 1] - middle) <= 0.0
                    && profile[k] != profile[k + 1]
            })
            .min_by_key(|&k| k.abs_diff(centre));
        let Some(k) = crossing else {
            continue;
        };
        let fraction = (middle - profile[k]) / (profile[k + 1] - profile[k]);
        let offset = -radius + (k as f64 + fraction) * STEP;
        points.push(([m[0] + offset * outward[0], m[1] + offset * outward[1]], g));
    }
    if points.len() < 4 {
        return None;
    }
    // Weighted total least squares: the centroid and the covariance's principal axis.
    let weight: f64 = points.iter().map(|p| p.1).sum();
    let cx = points.iter().map(|p| p.0[0] * p.1).sum::<f64>() / weight;
    let cy = points.iter().map(|p| p.0[1] * p.1).sum::<f64>() / weight;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (p, w) in &points {
        let (dx, dy) = (p[0] - cx, p[1] - cy);
        sxx += w * dx * dx;
        sxy += w * dx * dy;
        syy += w * dy * dy;
    }
    let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    Some(([cx, cy], [angle.cos(), angle.sin()]))
}

fn intersect(l1: ([f64; 2], [f64; 2]), l2: ([f64; 2], [f64; 2])) -> Option<[f64; 2]> {
    let (p, d) = l1;
    let (q, e) = l2;
    let denominator = d[0] * e[1] - d[1] * e[0];
    if denominator.abs() < 1e-6 {
        return None;
    }
    let t = ((q[0] - p[0]) * e[1] - (q[1] - p[1]) * e[0]) / denominator;
    Some([p[0] + t * d[0], p[1] + t * d[1]])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Camera;
    use crate::render::{render_marker, Scene};
    use geom::Pose;
    use nalgebra::{Translation3, UnitQuaternion, Vector3};

    fn camera() -> Camera {
        Camera::pinhole(640, 480, 600.0, 600.0, 319.5, 239.5)
    }

    fn facing(x: f64, y: f64, z: f64, roll: f64, tilt: f64) -> Pose {
        // The marker's z toward the camera: turn half a revolution about x, then roll and tilt.
        let rotation =
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI + tilt)
                * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), roll);
        Pose::from_parts(Translation3::new(x, y, z), rotation)
    }

    #[test]
    fn finds_each_dictionary_in_four_rotations_with_corners_in_opencv_order() {
        for dictionary in Dictionary::ALL {
            for (k, roll) in [0.0f64, 1.2, 2.9, -1.9].into_iter().enumerate() {
                let id = (7 * k + 3) % dictionary.codes().len();
                let pose = facing(0.02, -0.01, 0.6, roll, 0.3);
                let scene = Scene::new(camera(), 0.08);
                let image = render_marker(&scene, dictionary, id, &pose);
                let found = detect(&image, dictionary);
                assert_eq!(found.len(), 1, "{} id {id} roll {roll}", dictionary.name());
                assert_eq!(found[0].id as usize, id);
                let truth = scene.corners(&pose);
                for (c, t) in found[0].corners.iter().zip(&truth) {
                    assert!(
                        distance(*c, *t) < 0.3,
                        "{} corner {c:?} vs {t:?}",
                        dictionary.name()
                    );
                }
            }
        }
    }

    #[test]
    fn a_blank_square_or_a_marker_of_another_dictionary_is_not_a_marker() {
        let scene = Scene::new(camera(), 0.08);
        let pose = facing(0.0, 0.0, 0.5, 0.2, 0.1);
        let image = render_marker(&scene, Dictionary::Aruco6x6_250, 17, &pose);
        assert!(detect(&image, Dictionary::Aruco4x4_50).is_empty());
        assert!(detect(&GreyImage::filled(64, 48, 200), Dictionary::Aruco4x4_50).is_empty());
    }

    #[test]
    fn corrects_up_to_the_dictionarys_budget_of_flipped_bits() {
        let dictionary = Dictionary::Aruco6x6_250;
        let scene = Scene::new(camera(), 0.1);
        let pose = facing(0.0, 0.0, 0.5, 0.0, 0.0);
        let flip = |bits: usize| {
            let mut cells = dictionary.cells(5).unwrap();
            for cell in cells.iter_mut().take(bits) {
                *cell = !*cell;
            }
            detect(
                &scene.render_cells(dictionary.size(), &cells, &pose),
                dictionary,
            )
        };
        let budget = correctable_bits(dictionary) as usize;
        assert_eq!(budget, 3);
        let found = flip(budget);
        assert_eq!(
            (found.len(), found[0].id, found[0].hamming as usize),
            (1, 5, budget)
        );
        // One more flip is past the budget, and the dictionary's distance keeps it off every
        // other marker too.
        assert_eq!(flip(budget + 1), Vec::new());
    }
}
