//! Tiles PNG images into one contact sheet, row-major, `--columns` per row (default 3), on a
//! dark grey background with a 4-pixel gap; images of different sizes are centred in cells
//! of the largest size.
//!
//! `cargo run --release --example contact_sheet -- OUT.png [--columns N] IN.png...`
//! (`scripts/render-samples.sh` renders the sample models and calls it).

use anyhow::{bail, Context, Result};

const GAP: u32 = 4;
const BACKGROUND: image::Rgb<u8> = image::Rgb([40, 40, 40]);

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let out = args
        .next()
        .context("usage: contact_sheet OUT.png [--columns N] IN.png...")?;
    let mut columns = 3u32;
    let mut inputs = Vec::new();
    while let Some(a) = args.next() {
        if a == "--columns" {
            columns = args
                .next()
                .context("--columns needs a number")?
                .parse()
                .context("--columns needs a positive number")?;
        } else {
            inputs.push(a);
        }
    }
    if inputs.is_empty() || columns == 0 {
        bail!("nothing to tile: give at least one input PNG and --columns >= 1");
    }
    let images = inputs
        .iter()
        .map(|p| {
            image::open(p)
                .with_context(|| format!("reading {p}"))
                .map(|i| i.to_rgb8())
        })
        .collect::<Result<Vec<_>>>()?;
    let cell_w = images.iter().map(|i| i.width()).max().unwrap_or(1);
    let cell_h = images.iter().map(|i| i.height()).max().unwrap_or(1);
    let cols = columns.min(images.len() as u32);
    let rows = (images.len() as u32).div_ceil(cols);
    let mut sheet = image::RgbImage::from_pixel(
        cols * cell_w + (cols + 1) * GAP,
        rows * cell_h + (rows + 1) * GAP,
        BACKGROUND,
    );
    for (k, img) in images.iter().enumerate() {
        let (c, r) = (k as u32 % cols, k as u32 / cols);
        let x = GAP + c * (cell_w + GAP) + (cell_w - img.width()) / 2;
        let y = GAP + r * (cell_h + GAP) + (cell_h - img.height()) / 2;
        image::imageops::replace(&mut sheet, img, x as i64, y as i64);
    }
    // Written beside the target and renamed, so no half-written sheet is left behind.
    let tmp = format!("{out}.tmp.png");
    sheet.save(&tmp).with_context(|| format!("writing {tmp}"))?;
    std::fs::rename(&tmp, &out).with_context(|| format!("renaming {tmp} to {out}"))?;
    eprintln!("{out}: {} images, {cols} x {rows}", images.len());
    Ok(())
}
