//! Width, height and the fraction of non-white pixels of a PNG: the tests' look at a figure
//! (used by the integration tests and by the plot module's unit tests).

pub fn inspect(png_bytes: &[u8]) -> Result<(u32, u32, f64), String> {
    let dec = png::Decoder::new(std::io::Cursor::new(png_bytes));
    let mut reader = dec.read_info().map_err(|e| e.to_string())?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).map_err(|e| e.to_string())?;
    let px = &buf[..info.buffer_size()];
    let ink = px.chunks(3).filter(|p| p.iter().any(|c| *c < 245)).count() as f64 / (px.len() / 3) as f64;
    Ok((info.width, info.height, ink))
}
