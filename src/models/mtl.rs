//! MTL, the material libraries of OBJ files, read here rather than by tobj:
//! tobj's reader panics on a colour of one number (which the format allows)
//! and keeps no lines, so a value it read could not be placed in a message.
//!
//! Only what the Phong mapping uses is read (see `obj.rs`): `newmtl`, `Kd`,
//! `Ks`, `Ns`, `d`, `Ni`, `Ke`, `illum`, and the texture statements
//! `map_Kd`, `map_Ke`, `bump` (or `map_Bump`) and `norm` with their options
//! (`-bm` and `-clamp` are used, others get a warning); the other texture
//! statements (`map_Ks`, `disp`, ...) get a warning, and other statements
//! are passed over. The pictures are read by `obj.rs`. Values are checked
//! as the scene format checks them (`values.rs`), with two allowances for
//! what exporters commonly write: `Ni 0` is read as 1 and a `d` less than
//! 1% outside 0..1 as the end it is near, each with a warning.

use super::values::{self, check_material};
use crate::material::Material;
use crate::math::Rgb;
use crate::text::{NAME_CHARS, for_terminal};

/// How far outside 0..1 a `d` may be and still be read as 0 or 1.
const DISSOLVE_SLACK: f64 = 0.01;

/// What a library holds: its materials in order, with their names, the
/// pictures each names (in the same order), and the warnings about values
/// it had to adjust or statements it does not use.
pub(super) struct Library {
    pub materials: Vec<(String, Material)>,
    pub maps: Vec<Vec<MapStatement>>,
    pub warnings: Vec<String>,
}

/// What a material's picture stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum MapUse {
    /// `map_Kd`: the colour, times `Kd`.
    Color,
    /// `map_Ke`: the emission, times `Ke` (or 1 where there is none).
    Emission,
    /// `bump` or `map_Bump`: heights, their slope times `-bm`.
    Bump,
    /// `norm`: a tangent-space normal map.
    Normal,
}

/// A statement naming a picture, as read.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct MapStatement {
    /// What the picture stands for.
    pub usage: MapUse,
    /// The keyword as written, for messages.
    pub keyword: String,
    /// The picture's file, as written (relative to the library's folder).
    pub file: String,
    /// The statement's line.
    pub line: usize,
    /// `-bm`: how steep the bumps are (1 if not given).
    pub bump: f64,
    /// `-clamp on`: the picture is not repeated.
    pub clamp: bool,
    /// What the picture's colours are multiplied by: `Kd` for `map_Kd`,
    /// `Ke` (or 1 where there is none) for `map_Ke`, else 1.
    pub factor: Rgb,
}

/// The texture statements that are used, by keyword in lower case.
const USED_MAPS: [(&str, MapUse); 5] = [
    ("map_kd", MapUse::Color),
    ("map_ke", MapUse::Emission),
    ("bump", MapUse::Bump),
    ("map_bump", MapUse::Bump),
    ("norm", MapUse::Normal),
];

/// The texture statements that are not used, by keyword in lower case.
const UNUSED_MAPS: [&str; 10] = [
    "map_ka", "map_ks", "map_ns", "map_d", "map_tr", "disp", "decal", "refl", "map_pr", "map_pm",
];

/// Why a library cannot be used, at a line (from 1).
pub(super) enum Fault {
    /// A statement that does not parse: the library is left out.
    Syntax(usize, String),
    /// A value no material may have: the model is refused.
    Value(usize, String),
}

/// A value as read, with its line.
type At<T> = Option<(T, usize)>;

/// A material's statements as read.
struct Statements {
    name: String,
    line: usize,
    kd: At<[f64; 3]>,
    ks: At<[f64; 3]>,
    ns: At<f64>,
    d: At<f64>,
    ni: At<f64>,
    ke: At<[f64; 3]>,
    illum: At<u32>,
    maps: Vec<MapStatement>,
}

/// Reads the library `text`; `shown` names it in warnings.
pub(super) fn read(text: &str, shown: &str) -> Result<Library, Fault> {
    let mut read: Vec<Statements> = Vec::new();
    let mut notes = Adjusted::default();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let trimmed = raw.trim();
        let mut words = trimmed.split_whitespace();
        let Some(key) = words.next() else { continue };
        if key.starts_with('#') {
            continue;
        }
        if key == "newmtl" {
            let name = trimmed["newmtl".len()..].trim();
            if name.is_empty() {
                return Err(Fault::Syntax(line, "`newmtl` needs a name".into()));
            }
            read.push(Statements {
                name: name.to_owned(),
                line,
                kd: None,
                ks: None,
                ns: None,
                d: None,
                ni: None,
                ke: None,
                illum: None,
                maps: Vec::new(),
            });
            continue;
        }
        // Statements before the first `newmtl` belong to no material.
        let Some(current) = read.last_mut() else {
            continue;
        };
        let words: Vec<&str> = words.collect();
        let lower = key.to_ascii_lowercase();
        if let Some(&(_, usage)) = USED_MAPS.iter().find(|(k, _)| *k == lower) {
            let rest = trimmed[key.len()..].trim();
            current
                .maps
                .push(map_statement(key, usage, rest, line, &mut notes)?);
            continue;
        }
        if UNUSED_MAPS.contains(&lower.as_str()) {
            notes.unused.push((line, key.to_owned()));
            continue;
        }
        match key {
            "Kd" => current.kd = Some((rgb(key, &words, line)?, line)),
            "Ke" => current.ke = Some((rgb(key, &words, line)?, line)),
            "Ks" => current.ks = Some((rgb(key, &words, line)?, line)),
            "Ns" => current.ns = Some((number(key, &words, line)?, line)),
            "Ni" => current.ni = Some((number(key, &words, line)?, line)),
            "d" => {
                let words = match words.split_first() {
                    Some((&"-halo", rest)) => rest,
                    _ => &words[..],
                };
                current.d = Some((number(key, words, line)?, line));
            }
            "illum" => {
                let model = words.first().and_then(|w| w.parse::<u32>().ok());
                let Some(model) = model else {
                    return Err(Fault::Syntax(
                        line,
                        "expected `illum` and a whole number (an illumination model)".into(),
                    ));
                };
                current.illum = Some((model, line));
            }
            _ => {}
        }
    }
    let materials: Vec<(String, Material)> = read
        .iter()
        .map(|s| Ok((s.name.clone(), phong(s, &mut notes)?)))
        .collect::<Result<_, Fault>>()?;
    let maps = read
        .into_iter()
        .zip(&materials)
        .map(|(s, (_, m))| {
            let mut maps = s.maps;
            for map in &mut maps {
                map.factor = match map.usage {
                    MapUse::Color => m.color,
                    MapUse::Emission if s.ke.is_some() => m.emission,
                    _ => Rgb::ONE,
                };
            }
            maps
        })
        .collect();
    Ok(Library {
        materials,
        maps,
        warnings: notes.notes(shown),
    })
}

/// A texture statement's options and file (`rest`, after the keyword `key`
/// at `line`): `-bm` and `-clamp` are read, other options noted in
/// `notes` as not used.
fn map_statement(
    key: &str,
    usage: MapUse,
    rest: &str,
    line: usize,
    notes: &mut Adjusted,
) -> Result<MapStatement, Fault> {
    let mut statement = MapStatement {
        usage,
        keyword: key.to_owned(),
        file: String::new(),
        line,
        bump: 1.0,
        clamp: false,
        factor: Rgb::ONE,
    };
    let mut rest = rest;
    while let Some(option) = rest.strip_prefix('-') {
        let (name, after) = split_word(option);
        let (least, most) = option_arguments(name);
        let mut arguments = Vec::new();
        rest = after;
        while arguments.len() < most {
            let (word, after) = split_word(rest);
            // Variable counts end at the first word that is not a number.
            if word.is_empty() || (arguments.len() >= least && word.parse::<f64>().is_err()) {
                break;
            }
            arguments.push(word);
            rest = after;
        }
        if arguments.len() < least {
            return Err(Fault::Syntax(
                line,
                format!("`{key}`: the option `-{name}` needs a value"),
            ));
        }
        match (name, arguments.as_slice()) {
            ("bm", [amount]) => {
                statement.bump = amount
                    .parse::<f64>()
                    .ok()
                    .filter(|a| a.is_finite())
                    .ok_or_else(|| {
                        Fault::Syntax(line, format!("`{key}`: `-bm` needs a finite number"))
                    })?;
            }
            ("clamp", [on]) => statement.clamp = on.eq_ignore_ascii_case("on"),
            _ => notes.options.push((line, format!("-{name}"))),
        }
    }
    if rest.is_empty() {
        return Err(Fault::Syntax(line, format!("`{key}` needs a file name")));
    }
    statement.file = rest.to_owned();
    Ok(statement)
}

/// The first word of `text` and what follows it, trimmed.
fn split_word(text: &str) -> (&str, &str) {
    let text = text.trim_start();
    let end = text.find(char::is_whitespace).unwrap_or(text.len());
    (&text[..end], text[end..].trim_start())
}

/// How many values a texture option takes, at least and at most (an
/// option not in the format takes none).
fn option_arguments(name: &str) -> (usize, usize) {
    match name {
        "o" | "s" | "t" => (1, 3),
        "mm" => (2, 2),
        "blendu" | "blendv" | "boost" | "cc" | "clamp" | "imfchan" | "texres" | "bm" | "type" => {
            (1, 1)
        }
        _ => (0, 0),
    }
}

/// A colour statement's numbers: one (a grey, as the format allows) or three.
fn rgb(key: &str, words: &[&str], line: usize) -> Result<[f64; 3], Fault> {
    let numbers: Vec<f64> = words
        .iter()
        .take(3)
        .map_while(|w| w.parse::<f64>().ok())
        .collect();
    match numbers[..] {
        [v] if words.len() == 1 => Ok([v; 3]),
        [r, g, b] => Ok([r, g, b]),
        _ => Err(Fault::Syntax(
            line,
            format!("expected `{key}` and 1 or 3 numbers (r g b)"),
        )),
    }
}

fn number(key: &str, words: &[&str], line: usize) -> Result<f64, Fault> {
    words
        .first()
        .and_then(|w| w.parse::<f64>().ok())
        .ok_or_else(|| Fault::Syntax(line, format!("expected `{key}` and a number")))
}

/// The lines whose values were adjusted, by kind, for one warning each.
#[derive(Default)]
struct Adjusted {
    ni_zero: Vec<usize>,
    d_near: Vec<(usize, f64)>,
    /// Texture statements not used, with their keyword.
    unused: Vec<(usize, String)>,
    /// Options of texture statements not used.
    options: Vec<(usize, String)>,
}

impl Adjusted {
    fn notes(&self, shown: &str) -> Vec<String> {
        let more = |n: usize| match n {
            0 => String::new(),
            1 => " (and 1 more line)".to_owned(),
            n => format!(" (and {n} more lines)"),
        };
        let mut notes = Vec::new();
        if let Some(first) = self.ni_zero.first() {
            notes.push(format!(
                "{shown}: line {first}: `Ni 0` is read as 1, no refraction{}",
                more(self.ni_zero.len() - 1)
            ));
        }
        if let Some((first, v)) = self.d_near.first() {
            notes.push(format!(
                "{shown}: line {first}: `d {v}` is read as {}, the end of 0..1 it is near{}",
                v.clamp(0.0, 1.0),
                more(self.d_near.len() - 1)
            ));
        }
        if let Some((first, key)) = self.unused.first() {
            notes.push(format!(
                "{shown}: line {first}: `{}` is not used{}",
                for_terminal(key, NAME_CHARS),
                more(self.unused.len() - 1)
            ));
        }
        if let Some((first, option)) = self.options.first() {
            notes.push(format!(
                "{shown}: line {first}: the texture option `{}` is not used{}",
                for_terminal(option, NAME_CHARS),
                more(self.options.len() - 1)
            ));
        }
        notes
    }
}

/// The Phong material of a library's statements (mapping in `obj.rs`),
/// every value checked where it was written.
fn phong(s: &Statements, adjusted: &mut Adjusted) -> Result<Material, Fault> {
    let at = |key: &'static str, line: usize| {
        move |m: String| Fault::Value(line, format!("`{key}`: {m}"))
    };
    let d = Material::default();
    let color = match s.kd {
        Some((c, line)) => values::colour(c).map_err(at("Kd", line))?,
        None => d.color,
    };
    let specular = match s.ks {
        Some((c, line)) => values::colour(c).map_err(at("Ks", line))?,
        None => d.specular,
    };
    let shininess = match s.ns {
        Some((v, line)) => values::non_negative(v, "shininess").map_err(at("Ns", line))?,
        None => d.shininess,
    };
    let opacity = match s.d {
        Some((v, line)) if v.is_finite() && v != v.clamp(0.0, 1.0) => {
            if (v - v.clamp(0.0, 1.0)).abs() > DISSOLVE_SLACK {
                return Err(at("d", line)(values::fraction(v).unwrap_err()));
            }
            adjusted.d_near.push((line, v));
            v.clamp(0.0, 1.0)
        }
        Some((v, line)) => values::fraction(v).map_err(at("d", line))?,
        None => 1.0,
    };
    let ior = match s.ni {
        Some((0.0, line)) => {
            adjusted.ni_zero.push(line);
            1.0
        }
        Some((v, line)) => {
            values::positive(v, "the index of refraction").map_err(at("Ni", line))?
        }
        None => d.ior,
    };
    let emission = match s.ke {
        Some((c, line)) => values::colour(c).map_err(at("Ke", line))?,
        None => d.emission,
    };
    let reflects = s.illum.is_some_and(|(i, _)| i >= 3);
    let material = Material {
        color,
        diffuse: Rgb::ONE,
        specular,
        shininess,
        reflective: if reflects {
            (specular.element_sum() / 3.0).clamp(0.0, 1.0)
        } else {
            0.0
        },
        transparency: 1.0 - opacity,
        ior,
        emission,
        ..d
    };
    check_material(&material)
        .map_err(|f| Fault::Value(s.line, format!("material: {}: {}", f.field, f.message)))?;
    Ok(material)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value_fault(text: &str) -> (usize, String) {
        match read(text, "t.mtl") {
            Err(Fault::Value(line, m)) => (line, m),
            Err(Fault::Syntax(line, m)) => panic!("syntax at {line}: {m}"),
            Ok(_) => panic!("{text} was read"),
        }
    }

    #[test]
    fn values_are_read_and_checked_where_written() {
        let lib = read(
            "# x\nnewmtl a\nKd 0.5\nKs 0.1 0.2 0.3\nNs 10\nd 0.25\nNi 1.3\nillum 3\n",
            "t.mtl",
        )
        .ok()
        .unwrap();
        let (name, m) = &lib.materials[0];
        assert_eq!(name, "a");
        assert_eq!(m.color, Rgb::splat(0.5));
        assert_eq!((m.shininess, m.transparency, m.ior), (10.0, 0.75, 1.3));
        assert!((m.reflective - 0.2).abs() < 1e-12);
        assert!(lib.warnings.is_empty());
        assert_eq!(
            value_fault("newmtl a\nKd -1 0 0\n"),
            (
                2,
                "`Kd`: colour components must not be negative, found [-1.0, 0.0, 0.0]".into()
            )
        );
        assert_eq!(
            value_fault("newmtl a\n\nd 7\n"),
            (3, "`d`: expected a number from 0 to 1, found 7".into())
        );
        assert_eq!(
            value_fault("newmtl a\nNi -3\n").1,
            "`Ni`: the index of refraction must be positive, found -3"
        );
        assert_eq!(value_fault("newmtl a\nNs -1\n").0, 2);
        assert_eq!(value_fault("newmtl a\nKd nan 0 0\n").0, 2);
    }

    #[test]
    fn what_exporters_write_loosely_is_adjusted_with_a_warning() {
        let lib = read("newmtl a\nNi 0\nd 1.000001\nnewmtl b\nNi 0\n", "t.mtl")
            .ok()
            .unwrap();
        assert_eq!(lib.materials[0].1.ior, 1.0);
        assert_eq!(lib.materials[0].1.transparency, 0.0);
        assert_eq!(
            lib.warnings,
            [
                "t.mtl: line 2: `Ni 0` is read as 1, no refraction (and 1 more line)",
                "t.mtl: line 3: `d 1.000001` is read as 1, the end of 0..1 it is near"
            ]
        );
    }

    #[test]
    fn picture_statements_keep_their_options_file_and_factor() {
        let lib = read(
            "newmtl a\nmap_Kd -o 0.5 0.5 -clamp on my picture.png\nKd 0.5 0.25 1\n\
             map_Ke glow.png\nmap_Bump -bm -2 -imfchan l h.png\nnorm n.png\nmap_Ks s.png\n",
            "t.mtl",
        )
        .ok()
        .unwrap();
        let maps = &lib.maps[0];
        let summary: Vec<_> = maps
            .iter()
            .map(|m| (m.usage, m.file.as_str(), m.line, m.bump, m.clamp))
            .collect();
        assert_eq!(
            summary,
            [
                (MapUse::Color, "my picture.png", 2, 1.0, true),
                (MapUse::Emission, "glow.png", 4, 1.0, false),
                (MapUse::Bump, "h.png", 5, -2.0, false),
                (MapUse::Normal, "n.png", 6, 1.0, false),
            ]
        );
        // `Kd` given after its picture still multiplies it; `map_Ke`
        // without `Ke` is not darkened.
        assert_eq!(maps[0].factor, Rgb::new(0.5, 0.25, 1.0));
        assert_eq!(maps[1].factor, Rgb::ONE);
        assert_eq!(
            lib.warnings,
            [
                "t.mtl: line 7: `map_Ks` is not used",
                "t.mtl: line 2: the texture option `-o` is not used (and 1 more line)"
            ]
        );
        for (text, line) in [
            ("newmtl a\nmap_Kd\n", 2),
            ("newmtl a\nmap_Kd -clamp\n", 2),
            ("newmtl a\n\nbump -bm x h.png\n", 3),
        ] {
            match read(text, "t.mtl") {
                Err(Fault::Syntax(at, _)) => assert_eq!(at, line, "{text}"),
                _ => panic!("{text}"),
            }
        }
    }

    #[test]
    fn statements_that_do_not_parse_name_their_line() {
        for (text, line) in [
            ("newmtl\n", 1),
            ("newmtl a\nKd 1 0\n", 2),
            ("newmtl a\nKd red\n", 2),
            ("newmtl a\n\nillum x\n", 3),
        ] {
            match read(text, "t.mtl") {
                Err(Fault::Syntax(at, _)) => assert_eq!(at, line, "{text}"),
                _ => panic!("{text}"),
            }
        }
    }
}
