//! MTL material libraries, as far as a phone viewer draws them: `newmtl`, diffuse
//! colour `Kd`, opacity `d` / `Tr`, and the diffuse map `map_Kd`. A bad line in a
//! library is a warning (the geometry is still good), naming the library and the line.

use std::path::Path;

use meshwalk_mesh::{Material, Texture, TextureSource};

use crate::{image_problem, Context, Location};

/// Materials defined by the library at `path`, which the model referenced as
/// `reference` (texture paths in it are relative to the library's folder).
pub(crate) fn parse(
    bytes: &[u8],
    path: &Path,
    reference: &str,
    context: &mut Context,
) -> Vec<Material> {
    let folder = reference
        .rfind(['/', '\\'])
        .map_or("", |i| &reference[..=i]);
    let mut materials: Vec<Material> = Vec::new();
    for (index, line) in String::from_utf8_lossy(bytes).lines().enumerate() {
        let warn = |context: &mut Context, message: String| {
            context.warn_in(path, Location::Line(index + 1), message);
        };
        let line = line.trim();
        let (keyword, rest) = line
            .split_once(|c: char| c.is_ascii_whitespace())
            .map_or((line, ""), |(k, r)| (k, r.trim()));
        if keyword == "newmtl" {
            materials.push(Material::named(rest));
            continue;
        }
        let Some(material) = materials.last_mut() else {
            continue;
        };
        match keyword {
            "Kd" => match colour(rest) {
                Some(rgb) => material.base_color[..3].copy_from_slice(&rgb),
                None => warn(context, format!("`Kd {rest}` is not a colour; ignored")),
            },
            "d" | "Tr" => match rest.parse::<f32>() {
                Ok(value) if (0.0..=1.0).contains(&value) => {
                    material.base_color[3] = if keyword == "d" { value } else { 1.0 - value };
                }
                _ => warn(
                    context,
                    format!("`{keyword} {rest}` is not an opacity in 0..1; ignored"),
                ),
            },
            "map_Kd" => {
                let Some(file) = map_file(rest) else {
                    warn(context, "`map_Kd` names no file; ignored".into());
                    continue;
                };
                let uri = format!("{folder}{file}");
                let source = match context.assets.locate(&uri) {
                    Ok(found) => TextureSource::File(found),
                    Err(refusal) => {
                        warn(context, format!("texture `{uri}` {refusal}"));
                        TextureSource::Missing
                    }
                };
                let texture = Texture { uri, source };
                if let Some(problem) = image_problem(&texture) {
                    warn(context, problem);
                }
                material.texture = Some(texture);
            }
            _ => {}
        }
    }
    materials
}

fn colour(rest: &str) -> Option<[f32; 3]> {
    let mut values = rest.split_ascii_whitespace().map(str::parse::<f32>);
    let mut rgb = [0.0; 3];
    for value in &mut rgb {
        *value = values.next()?.ok().filter(|v| v.is_finite())?;
    }
    Some(rgb)
}

/// The file of a `map_Kd` line, after its options (`-s 1 1 1`, `-clamp on`, `-bm 0.5`).
fn map_file(rest: &str) -> Option<&str> {
    let mut tokens = rest.split_ascii_whitespace().peekable();
    let mut last_option_end = 0;
    while let Some(token) = tokens.next() {
        if !token.starts_with('-') || token.parse::<f64>().is_ok() {
            break;
        }
        // Skip the option's numeric or on/off arguments.
        while tokens
            .peek()
            .is_some_and(|t| t.parse::<f64>().is_ok() || *t == "on" || *t == "off")
        {
            tokens.next();
        }
        let next = tokens.peek().copied();
        last_option_end = next.map_or(rest.len(), |t| offset_of(rest, t));
    }
    let file = rest[last_option_end..].trim();
    (!file.is_empty()).then_some(file)
}

fn offset_of(whole: &str, part: &str) -> usize {
    part.as_ptr() as usize - whole.as_ptr() as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_options_are_skipped_and_spaces_in_names_kept() {
        assert_eq!(map_file("wall.png"), Some("wall.png"));
        assert_eq!(
            map_file("-s 1 1 1 -clamp on my wall.png"),
            Some("my wall.png")
        );
        assert_eq!(map_file("-bm 0.5"), None);
    }
}
