//! WebM files from encoded video frames (the page's "Record video": the browser's
//! `VideoEncoder` encodes each frame, this puts them in a file), written with
//! `mkv-element`. Every frame carries the clip's own time, not the moment it was
//! encoded, so a slow or loaded machine gives the same video, only later; the file says
//! how long it lasts (the `Duration` a recorder's WebM leaves out), and the last frame
//! says how long it shows.

use bytes::Bytes;
use mkv_element::io::blocking_impl::WriteTo;
use mkv_element::prelude::*;
use mkv_element::ClusterBlock;

/// One encoded frame.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EncodedFrame {
    /// When it shows, ms from the start of the clip.
    pub at_ms: u64,
    /// A key frame (decodable alone: a cluster starts there).
    pub key: bool,
    /// The codec's bytes.
    pub data: Vec<u8>,
}

/// The Matroska codec id of a WebCodecs codec string ("vp8" → `V_VP8`, "vp09.…" → `V_VP9`).
pub fn codec_id(codec: &str) -> Option<&'static str> {
    match codec {
        "vp8" => Some("V_VP8"),
        c if c.starts_with("vp09.") || c == "vp9" => Some("V_VP9"),
        _ => None,
    }
}

/// A cluster's blocks carry 16-bit times relative to it: a cluster starts at each key
/// frame, and before a block would be this far from its cluster's start.
const CLUSTER_SPAN_MS: u64 = 30_000;

/// The WebM file of `frames` (in order of time, the first a key frame), `width` ×
/// `height` pixels, `codec` a Matroska codec id (`V_VP8`, `V_VP9`), lasting
/// `duration_ms` (the last frame shows until then).
pub fn mux(
    codec: &str,
    (width, height): (u32, u32),
    frames: &[EncodedFrame],
    duration_ms: u64,
) -> Result<Vec<u8>, String> {
    let first = frames.first().ok_or("the video has no frames")?;
    if !first.key {
        return Err("the video's first frame is not a key frame".into());
    }
    if frames.windows(2).any(|w| w[1].at_ms < w[0].at_ms) {
        return Err("the video's frames are out of order".into());
    }
    let last_at = frames.last().map_or(0, |f| f.at_ms);
    if duration_ms <= last_at {
        return Err(format!(
            "the video lasts {duration_ms} ms, but its last frame is at {last_at} ms"
        ));
    }
    let mut clusters: Vec<Cluster> = Vec::new();
    let mut previous_at = 0;
    for (i, f) in frames.iter().enumerate() {
        let start = clusters.last().map(|c| *c.timestamp);
        let start = match start {
            Some(s) if !f.key && f.at_ms - s < CLUSTER_SPAN_MS => s,
            _ => {
                clusters.push(Cluster {
                    timestamp: Timestamp(f.at_ms),
                    ..Default::default()
                });
                f.at_ms
            }
        };
        let relative = (f.at_ms - start) as i16;
        let cluster = clusters.last_mut().expect("a cluster was started");
        let block: ClusterBlock = if i + 1 == frames.len() {
            // The last frame says how long it shows: a BlockGroup with a duration.
            BlockGroup {
                block: Block(block_bytes(relative, 0, &f.data)),
                block_duration: Some(BlockDuration(duration_ms - f.at_ms)),
                reference_block: if f.key {
                    vec![]
                } else {
                    vec![ReferenceBlock(previous_at as i64 - f.at_ms as i64)]
                },
                ..Default::default()
            }
            .into()
        } else {
            let flags = if f.key { 0x80 } else { 0 };
            SimpleBlock(block_bytes(relative, flags, &f.data)).into()
        };
        cluster.blocks.push(block);
        previous_at = f.at_ms;
    }
    let ebml = Ebml {
        ebml_version: Some(EbmlVersion(1)),
        ebml_read_version: Some(EbmlReadVersion(1)),
        ebml_max_id_length: EbmlMaxIdLength(4),
        ebml_max_size_length: EbmlMaxSizeLength(8),
        doc_type: Some(DocType("webm".into())),
        doc_type_version: Some(DocTypeVersion(4)),
        doc_type_read_version: Some(DocTypeReadVersion(2)),
        ..Default::default()
    };
    let segment = Segment {
        info: Info {
            timestamp_scale: TimestampScale(1_000_000),
            muxing_app: MuxingApp("3DFlow".into()),
            writing_app: WritingApp("3DFlow".into()),
            duration: Some(Duration(duration_ms as f64)),
            ..Default::default()
        },
        tracks: Some(Tracks {
            track_entry: vec![TrackEntry {
                track_number: TrackNumber(1),
                track_uid: TrackUid(1),
                track_type: TrackType(1),
                flag_lacing: FlagLacing(0),
                codec_id: CodecId(codec.into()),
                video: Some(Video {
                    pixel_width: PixelWidth(width as u64),
                    pixel_height: PixelHeight(height as u64),
                    ..Default::default()
                }),
                ..Default::default()
            }],
            ..Default::default()
        }),
        cluster: clusters,
        crc32: None,
        void: None,
        seek_head: vec![],
        cues: None,
        attachments: None,
        chapters: None,
        tags: vec![],
    };
    let mut out = Vec::with_capacity(frames.iter().map(|f| f.data.len() + 16).sum::<usize>() + 512);
    ebml.write_to(&mut out)
        .and_then(|_| segment.write_to(&mut out))
        .map_err(|e| format!("the video could not be written ({e})"))?;
    Ok(out)
}

/// A block's bytes: track 1, the time relative to its cluster, the flags, the frame.
fn block_bytes(relative_ms: i16, flags: u8, data: &[u8]) -> Bytes {
    let mut b = Vec::with_capacity(data.len() + 4);
    b.push(0x81);
    b.extend_from_slice(&relative_ms.to_be_bytes());
    b.push(flags);
    b.extend_from_slice(data);
    Bytes::from(b)
}

/// `rgba` (`w` × `h`) as a frame of `fw` × `fh`: the top-left part that fits, the rest
/// black (a view resized while a clip is made keeps the clip's first size).
pub fn fit_rgba(rgba: &[u8], (w, h): (u32, u32), (fw, fh): (u32, u32)) -> Vec<u8> {
    let (w, h, fw, fh) = (w as usize, h as usize, fw as usize, fh as usize);
    if (w, h) == (fw, fh) && rgba.len() == w * h * 4 {
        return rgba.to_vec();
    }
    let mut out = vec![0u8; fw * fh * 4];
    for px in out.chunks_exact_mut(4) {
        px[3] = 255;
    }
    let cols = w.min(fw) * 4;
    for y in 0..h.min(fh) {
        let (s, d) = (y * w * 4, y * fw * 4);
        if let (Some(src), Some(dst)) = (rgba.get(s..s + cols), out.get_mut(d..d + cols)) {
            dst.copy_from_slice(src);
        }
    }
    out
}

/// A video's size for a view of `w` × `h` pixels: even, as the encoders want, and at
/// least 2 × 2.
pub fn even_size(w: u32, h: u32) -> (u32, u32) {
    ((w & !1).max(2), (h & !1).max(2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use mkv_element::io::blocking_impl::ReadFrom;

    fn frame(at_ms: u64, key: bool) -> EncodedFrame {
        EncodedFrame {
            at_ms,
            key,
            data: vec![at_ms as u8; 10 + (at_ms % 7) as usize],
        }
    }

    /// (time, key, bytes) of a frame read back.
    type Read = (u64, bool, Vec<u8>);

    /// What a reader finds: every frame, the duration, the size, the codec, and how long
    /// the last frame says it shows.
    fn read_back(file: &[u8]) -> (Vec<Read>, f64, (u64, u64), String, u64) {
        let mut r = file;
        let ebml = Ebml::read_from(&mut r).expect("EBML header");
        assert_eq!(ebml.doc_type.as_ref().map(|d| d.0.as_str()), Some("webm"));
        let seg = Segment::read_from(&mut r).expect("segment");
        assert!(r.is_empty(), "nothing after the segment");
        let track = &seg.tracks.as_ref().expect("tracks").track_entry[0];
        let video = track.video.as_ref().expect("video");
        let (mut frames, mut last) = (vec![], 0);
        for c in &seg.cluster {
            for f in c.frames() {
                let f = f.expect("frame");
                let data: Vec<u8> = match f.data {
                    mkv_element::FrameData::Single(d) => d.to_vec(),
                    other => panic!("laced: {other:?}"),
                };
                last = f.duration.map_or(0, |d| d.get());
                frames.push((f.timestamp as u64, f.is_keyframe, data));
            }
        }
        (
            frames,
            seg.info.duration.map_or(0.0, |d| d.0),
            (*video.pixel_width, *video.pixel_height),
            track.codec_id.0.clone(),
            last,
        )
    }

    #[test]
    fn frames_come_back_at_their_times_with_the_duration() {
        let frames = [
            frame(0, true),
            frame(600, true),
            frame(1200, true),
            frame(1800, true),
        ];
        let file = mux("V_VP8", (640, 360), &frames, 3000).expect("mux");
        let (got, duration, size, codec, last) = read_back(&file);
        assert_eq!(duration, 3000.0);
        assert_eq!(last, 1200, "the last step shows until the end");
        assert_eq!(size, (640, 360));
        assert_eq!(codec, "V_VP8");
        let want: Vec<_> = frames
            .iter()
            .map(|f| (f.at_ms, f.key, f.data.clone()))
            .collect();
        assert_eq!(got, want);
    }

    #[test]
    fn a_long_moving_clip_spans_clusters_and_keeps_every_frame() {
        // 30 frames a second for 70 s, a key frame a second: clusters at key frames, and
        // inside 16-bit relative times.
        let frames: Vec<_> = (0..2100u64)
            .map(|i| frame(i * 1000 / 30, i % 30 == 0))
            .collect();
        let file = mux("V_VP9", (320, 180), &frames, 70_000).expect("mux");
        let (got, duration, _, codec, last) = read_back(&file);
        assert_eq!(last, 70_000 - 2099 * 1000 / 30);
        assert_eq!((duration, codec.as_str()), (70_000.0, "V_VP9"));
        assert_eq!(got.len(), frames.len());
        for (g, f) in got.iter().zip(&frames) {
            assert_eq!((g.0, g.1, &g.2), (f.at_ms, f.key, &f.data));
        }
        // Key frames 40 s apart still stay within a cluster's reach.
        let sparse = [
            frame(0, true),
            frame(20_000, false),
            frame(40_000, false),
            frame(65_000, false),
        ];
        let (got, ..) = read_back(&mux("V_VP8", (2, 2), &sparse, 66_000).expect("mux"));
        assert_eq!(
            got.iter().map(|g| g.0).collect::<Vec<_>>(),
            [0, 20_000, 40_000, 65_000]
        );
    }

    #[test]
    fn bad_frame_lists_are_refused() {
        assert!(mux("V_VP8", (2, 2), &[], 10).is_err());
        assert!(mux("V_VP8", (2, 2), &[frame(0, false)], 10).is_err());
        assert!(mux(
            "V_VP8",
            (2, 2),
            &[frame(0, true), frame(5, false), frame(3, false)],
            10
        )
        .is_err());
        let e = mux("V_VP8", (2, 2), &[frame(0, true), frame(10, false)], 10)
            .expect_err("past the end");
        assert!(e.contains("10 ms"), "{e}");
    }

    #[test]
    fn codecs_and_sizes() {
        assert_eq!(codec_id("vp8"), Some("V_VP8"));
        assert_eq!(codec_id("vp09.00.10.08"), Some("V_VP9"));
        assert_eq!(codec_id("avc1.42001f"), None);
        assert_eq!(even_size(935, 513), (934, 512));
        assert_eq!(even_size(1, 0), (2, 2));
    }

    #[test]
    fn a_frame_of_another_size_is_cut_or_padded() {
        let px = |x: u8, y: u8| [x, y, 7, 255];
        let rgba: Vec<u8> = (0..3u8)
            .flat_map(|y| (0..4u8).flat_map(move |x| px(x, y)))
            .collect();
        assert_eq!(fit_rgba(&rgba, (4, 3), (4, 3)), rgba);
        let cut = fit_rgba(&rgba, (4, 3), (2, 2));
        assert_eq!(cut, [px(0, 0), px(1, 0), px(0, 1), px(1, 1)].concat());
        let padded = fit_rgba(&rgba, (4, 3), (5, 4));
        assert_eq!(padded.len(), 5 * 4 * 4);
        assert_eq!(&padded[..16], &rgba[..16]);
        assert_eq!(
            &padded[16..20],
            &[0, 0, 0, 255],
            "black past the right edge"
        );
        assert_eq!(&padded[3 * 20..3 * 20 + 4], &[0, 0, 0, 255], "black below");
        // A short buffer gives a black frame, not a panic.
        assert_eq!(fit_rgba(&[1, 2], (4, 3), (1, 1)), [0, 0, 0, 255]);
    }
}
