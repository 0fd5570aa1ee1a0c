//! "Export GIF": frames of the 3D view (RGBA, as the page captured them) scaled to the
//! chosen width and encoded as an animated GIF that loops, each frame with its own
//! palette (the `gif` crate's NeuQuant), each with its own delay.

use gif::{Encoder, Frame, Repeat};

/// The largest side a GIF may have (its header holds 16 bits).
pub const MAX_SIDE: u32 = u16::MAX as u32;

/// NeuQuant's speed (1 best … 30 fastest): 10 is the crate's own default, good on the
/// smooth shading of a mesh.
const SPEED: i32 = 10;

/// The size a `w` × `h` frame is encoded at for a chosen `width` (`None` or 0: as
/// captured): never larger than captured, the aspect kept, at least 1 × 1.
pub fn scaled_size(w: u32, h: u32, width: Option<u32>) -> (u32, u32) {
    let (w, h) = (w.max(1), h.max(1));
    let ow = match width {
        Some(x) if x > 0 => x.min(w),
        _ => w,
    };
    let oh = ((h as u64 * ow as u64 + w as u64 / 2) / w as u64).max(1) as u32;
    (ow.min(MAX_SIDE), oh.min(MAX_SIDE))
}

/// `rgba` (`w` × `h`) scaled down to `ow` × `oh` by averaging: each pixel of the result
/// is the area-weighted mean of the source pixels it covers (alpha made opaque).
pub fn downscale(rgba: &[u8], w: u32, h: u32, ow: u32, oh: u32) -> Vec<u8> {
    let (w, h, ow, oh) = (w as usize, h as usize, ow as usize, oh as usize);
    if ow == w && oh == h {
        let mut out = rgba.to_vec();
        for p in out.chunks_exact_mut(4) {
            p[3] = 255;
        }
        return out;
    }
    // Each output column (row) covers [i·w/ow, (i+1)·w/ow) of the source: the source
    // pixels it overlaps and by how much, in units of 1/ow of a pixel.
    let spans = |n: usize, on: usize| -> Vec<Vec<(usize, u64)>> {
        (0..on)
            .map(|i| {
                let (a, b) = (i * n, (i + 1) * n); // in source pixels × on
                let mut v = Vec::new();
                let mut s = a / on;
                while s * on < b && s < n {
                    let lo = a.max(s * on);
                    let hi = b.min((s + 1) * on);
                    if hi > lo {
                        v.push((s, (hi - lo) as u64));
                    }
                    s += 1;
                }
                v
            })
            .collect()
    };
    let xs = spans(w, ow);
    let ys = spans(h, oh);
    let mut out = vec![255u8; ow * oh * 4];
    // Each output pixel covers an area of (w/ow)·(h/oh) source pixels: in the units
    // above, w·h.
    let area = (w * h) as u64;
    for (oy, ry) in ys.iter().enumerate() {
        for (ox, rx) in xs.iter().enumerate() {
            let mut sum = [0u64; 3];
            for &(sy, wy) in ry {
                for &(sx, wx) in rx {
                    let i = (sy * w + sx) * 4;
                    for (c, s) in sum.iter_mut().enumerate() {
                        *s += rgba.get(i + c).copied().unwrap_or(0) as u64 * wx * wy;
                    }
                }
            }
            let o = (oy * ow + ox) * 4;
            for (c, s) in sum.iter().enumerate() {
                out[o + c] = ((s + area / 2) / area) as u8;
            }
        }
    }
    out
}

/// An animated GIF being written.
pub struct GifWriter {
    encoder: Encoder<Vec<u8>>,
    width: u32,
    height: u32,
    frames: usize,
}

impl GifWriter {
    /// A GIF of `width` × `height` that loops forever.
    pub fn new(width: u32, height: u32) -> Result<GifWriter, String> {
        if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
            return Err(format!(
                "a GIF cannot be {width} × {height} pixels (1 to {MAX_SIDE} a side)"
            ));
        }
        let mut encoder = Encoder::new(Vec::new(), width as u16, height as u16, &[])
            .map_err(|e| format!("the GIF could not be started ({e})"))?;
        encoder
            .set_repeat(Repeat::Infinite)
            .map_err(|e| format!("the GIF could not be started ({e})"))?;
        Ok(GifWriter {
            encoder,
            width,
            height,
            frames: 0,
        })
    }

    /// Its size.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Frames written.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Adds `rgba` (`w` × `h` as captured) shown for `delay_cs` hundredths of a second,
    /// scaled to the GIF's size.
    pub fn push(&mut self, rgba: &[u8], w: u32, h: u32, delay_cs: u16) -> Result<(), String> {
        if rgba.len() as u64 != w as u64 * h as u64 * 4 {
            return Err(format!(
                "a GIF frame of {w} × {h} pixels came with {} bytes instead of {}",
                rgba.len(),
                w as u64 * h as u64 * 4
            ));
        }
        let mut px = downscale(rgba, w, h, self.width, self.height);
        let mut frame =
            Frame::from_rgba_speed(self.width as u16, self.height as u16, &mut px, SPEED);
        frame.delay = delay_cs.max(2);
        self.encoder
            .write_frame(&frame)
            .map_err(|e| format!("a GIF frame could not be written ({e})"))?;
        self.frames += 1;
        Ok(())
    }

    /// The file.
    pub fn finish(self) -> Result<Vec<u8>, String> {
        if self.frames == 0 {
            return Err("the GIF has no frames".into());
        }
        self.encoder
            .into_inner()
            .map_err(|e| format!("the GIF could not be finished ({e})"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The slow twin: every output pixel is the mean of the source pixels it covers,
    /// sampled on a fine grid (exact where the scale is a whole number).
    fn mean_of_block(rgba: &[u8], w: usize, ox: usize, oy: usize, k: usize) -> [u8; 3] {
        let mut s = [0u32; 3];
        for y in oy * k..(oy + 1) * k {
            for x in ox * k..(ox + 1) * k {
                for c in 0..3 {
                    s[c] += rgba[(y * w + x) * 4 + c] as u32;
                }
            }
        }
        let n = (k * k) as u32;
        [0, 1, 2].map(|c| ((s[c] + n / 2) / n) as u8)
    }

    fn noise(w: usize, h: usize, seed: u64) -> Vec<u8> {
        let mut x = seed | 1;
        (0..w * h * 4)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 24) as u8
            })
            .collect()
    }

    #[test]
    fn downscaling_averages_what_each_pixel_covers() {
        for seed in 1..6u64 {
            let (w, h, k) = (12usize, 8usize, 2 + seed as usize % 3);
            let (w, h) = (w * k / 2 * 2, h * k / 2 * 2);
            let src = noise(w, h, seed);
            let (ow, oh) = (w / k, h / k);
            let out = downscale(&src, w as u32, h as u32, ow as u32, oh as u32);
            for oy in 0..oh {
                for ox in 0..ow {
                    let o = (oy * ow + ox) * 4;
                    assert_eq!(
                        out[o..o + 3],
                        mean_of_block(&src, w, ox, oy, k),
                        "seed {seed}"
                    );
                    assert_eq!(out[o + 3], 255);
                }
            }
        }
        // A flat image stays flat at any scale, whole or not.
        let flat: Vec<u8> = [40u8, 120, 200, 7].repeat(101 * 67);
        let out = downscale(&flat, 101, 67, 33, 22);
        assert!(out.chunks_exact(4).all(|p| p == [40, 120, 200, 255]));
        // The same size: a copy, made opaque.
        assert_eq!(downscale(&flat, 101, 67, 101, 67)[..4], [40, 120, 200, 255]);
    }

    #[test]
    fn the_size_keeps_the_aspect_and_never_grows() {
        assert_eq!(scaled_size(934, 513, Some(480)), (480, 264));
        assert_eq!(scaled_size(934, 513, None), (934, 513));
        assert_eq!(scaled_size(934, 513, Some(0)), (934, 513));
        assert_eq!(scaled_size(300, 200, Some(640)), (300, 200));
        assert_eq!(scaled_size(1000, 1, Some(10)), (10, 1));
        assert_eq!(scaled_size(0, 0, Some(10)), (1, 1));
    }

    #[test]
    fn the_gif_reads_back_with_its_frames_size_and_delays() {
        let (w, h) = (64u32, 40u32);
        let mut g = GifWriter::new(32, 20).expect("starts");
        for (k, delay) in [(1u64, 60u16), (2, 60), (3, 120)] {
            g.push(&noise(w as usize, h as usize, k), w, h, delay)
                .expect("frame");
        }
        assert_eq!(g.frames(), 3);
        assert!(
            g.push(&[0; 10], w, h, 10).is_err(),
            "wrong length is an error"
        );
        let bytes = g.finish().expect("finishes");
        assert_eq!(&bytes[..6], b"GIF89a");
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::RGBA);
        let mut d = opts.read_info(bytes.as_slice()).expect("a GIF");
        assert_eq!((d.width(), d.height()), (32, 20));
        let mut delays = Vec::new();
        while let Some(f) = d.read_next_frame().expect("frame reads") {
            assert_eq!((f.width, f.height), (32, 20));
            assert!(f.palette.is_some(), "each frame has its own palette");
            delays.push(f.delay);
        }
        assert_eq!(delays, [60, 60, 120]);
        assert!(GifWriter::new(0, 5).is_err());
        assert!(
            GifWriter::new(5, 5).expect("ok").finish().is_err(),
            "no frames"
        );
    }
}
