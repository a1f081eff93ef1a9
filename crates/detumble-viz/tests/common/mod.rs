//! Helpers shared by the viz integration tests.

/// (width, height, distinct RGB colours up to 1000) of a PNG; a blank picture has one or two.
pub fn png_info(bytes: &[u8]) -> (u32, u32, usize) {
    let dec = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut r = dec.read_info().expect("a PNG");
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).expect("a PNG frame");
    let ch = info.color_type.samples();
    let mut set = std::collections::HashSet::new();
    for px in buf[..info.buffer_size()].chunks(ch) {
        set.insert(px[..3.min(ch)].to_vec());
        if set.len() >= 1000 {
            break;
        }
    }
    (info.width, info.height, set.len())
}
