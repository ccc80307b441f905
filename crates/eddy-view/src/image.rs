//! RGB images, their PNG and animated PNG files, and contact sheets.

use std::path::Path;

use eddy_io::write_atomic;

use crate::ViewError;

/// An 8-bit RGB image, rows top to bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// `width × height` pixels, row by row from the top left.
    pub pixels: Vec<[u8; 3]>,
}

impl Image {
    /// An image of one colour.
    pub fn filled(width: u32, height: u32, colour: [u8; 3]) -> Self {
        Image {
            width,
            height,
            pixels: vec![colour; width as usize * height as usize],
        }
    }

    /// The pixel at column `x`, row `y` (from the top).
    ///
    /// # Panics
    /// If `(x, y)` is outside the image.
    #[allow(clippy::panic)]
    pub fn get(&self, x: u32, y: u32) -> [u8; 3] {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside the image"
        );
        self.pixels[(y * self.width + x) as usize]
    }

    /// Blends `colour` over the pixel `(x, y)` with coverage `alpha` in
    /// `[0, 1]`; outside the image it does nothing.
    pub fn blend(&mut self, x: i64, y: i64, colour: [u8; 3], alpha: f32) {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) {
            return;
        }
        let a = alpha.clamp(0.0, 1.0);
        let p = &mut self.pixels[(y as u32 * self.width + x as u32) as usize];
        for c in 0..3 {
            p[c] = (f32::from(p[c]) * (1.0 - a) + f32::from(colour[c]) * a).round() as u8;
        }
    }

    /// The image shrunk by `factor` in each direction, each pixel the mean
    /// of the `factor × factor` block it replaces (a contact sheet's
    /// thumbnails).
    pub fn shrunk(&self, factor: u32) -> Image {
        let f = factor.max(1);
        let (w, h) = ((self.width / f).max(1), (self.height / f).max(1));
        let mut out = Image::filled(w, h, [0; 3]);
        for y in 0..h {
            for x in 0..w {
                let mut sum = [0u32; 3];
                let mut count = 0;
                for sy in y * f..((y + 1) * f).min(self.height) {
                    for sx in x * f..((x + 1) * f).min(self.width) {
                        let p = self.get(sx, sy);
                        (0..3).for_each(|c| sum[c] += u32::from(p[c]));
                        count += 1;
                    }
                }
                out.pixels[(y * w + x) as usize] = sum.map(|s| (s / count.max(1)) as u8);
            }
        }
        out
    }

    /// Copies `other` into this image with its top left at `(x, y)`
    /// (clipped at the edges).
    pub fn paste(&mut self, other: &Image, x: u32, y: u32) {
        for oy in 0..other.height.min(self.height.saturating_sub(y)) {
            for ox in 0..other.width.min(self.width.saturating_sub(x)) {
                self.pixels[((y + oy) * self.width + x + ox) as usize] = other.get(ox, oy);
            }
        }
    }

    /// The raw bytes, RGB RGB ..., row by row.
    fn bytes(&self) -> Vec<u8> {
        self.pixels.iter().flatten().copied().collect()
    }

    /// The image as a PNG file's bytes.
    ///
    /// # Errors
    /// If the encoder fails (it does not for a well-formed image).
    pub fn to_png(&self) -> Result<Vec<u8>, ViewError> {
        let mut out = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut out, self.width, self.height);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder.write_header()?;
            writer.write_image_data(&self.bytes())?;
            writer.finish()?;
        }
        Ok(out)
    }

    /// Writes the image as a PNG file (atomically).
    ///
    /// # Errors
    /// If the file cannot be written.
    pub fn write_png(&self, path: &Path) -> Result<(), ViewError> {
        let bytes = self.to_png()?;
        write_atomic(path, |w| w.write_all(&bytes))?;
        Ok(())
    }
}

/// A contact sheet: `images` side by side, `columns` to a row, each
/// shrunk by `shrink`, on `background` with a few pixels between them.
/// The images must be of one size (a run's frames are).
///
/// # Errors
/// If there are no images, or they differ in size.
pub fn contact_sheet(
    images: &[Image],
    columns: u32,
    shrink: u32,
    background: [u8; 3],
) -> Result<Image, ViewError> {
    let first = images
        .first()
        .ok_or_else(|| ViewError::Input("a contact sheet needs at least one image".into()))?;
    if images
        .iter()
        .any(|i| (i.width, i.height) != (first.width, first.height))
    {
        return Err(ViewError::Input(
            "a contact sheet's images must be of one size".into(),
        ));
    }
    let columns = columns.clamp(1, images.len() as u32);
    let rows = (images.len() as u32).div_ceil(columns);
    let gap = 4;
    let (w, h) = (
        (first.width / shrink.max(1)).max(1),
        (first.height / shrink.max(1)).max(1),
    );
    let mut sheet = Image::filled(
        columns * (w + gap) + gap,
        rows * (h + gap) + gap,
        background,
    );
    for (k, image) in images.iter().enumerate() {
        let (col, row) = (k as u32 % columns, k as u32 / columns);
        sheet.paste(
            &image.shrunk(shrink),
            gap + col * (w + gap),
            gap + row * (h + gap),
        );
    }
    Ok(sheet)
}

/// Writes `frames` as an animated PNG (APNG: every browser plays it, and
/// a viewer that does not know APNG shows the first frame), `fps` frames a
/// second, looping forever.
///
/// # Errors
/// If there are no frames, they differ in size, or the file cannot be
/// written.
pub fn write_apng(path: &Path, frames: &[Image], fps: u16) -> Result<(), ViewError> {
    let first = frames
        .first()
        .ok_or_else(|| ViewError::Input("an animation needs at least one frame".into()))?;
    if frames
        .iter()
        .any(|i| (i.width, i.height) != (first.width, first.height))
    {
        return Err(ViewError::Input(
            "an animation's frames must be of one size".into(),
        ));
    }
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, first.width, first.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_animated(frames.len() as u32, 0)?;
        encoder.set_frame_delay(1, fps.max(1))?;
        let mut writer = encoder.write_header()?;
        for frame in frames {
            writer.write_image_data(&frame.bytes())?;
        }
        writer.finish()?;
    }
    write_atomic(path, |w| w.write_all(&out))?;
    Ok(())
}
