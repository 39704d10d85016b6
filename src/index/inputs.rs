//! Which files a batch takes: folders searched recursively for the mesh extensions, files taken
//! whatever their name, glob patterns the shell did not expand; and each file's SHA-256, by which
//! a rerun skips what is indexed.

use super::Error;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// The extensions a folder or pattern is searched for, any case (files named explicitly are
/// taken whatever their name; the reader goes by content).
pub const MESH_EXTENSIONS: [&str; 7] = ["stl", "ply", "obj", "off", "bdf", "nas", "dat"];

/// One input file: where to read it, and the path the index records.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Input {
    /// The file to open.
    pub file: PathBuf,
    /// As given, or relative to the folder given (index-v1's `path`).
    pub shown: String,
}

fn has_mesh_extension(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| MESH_EXTENSIONS.iter().any(|m| e.eq_ignore_ascii_case(m)))
}

fn is_pattern(s: &str) -> bool {
    s.contains(['*', '?', '['])
}

/// Calls `each` on every mesh file of `dir`, recursively, in name order; relative paths are
/// taken from `root`. Symbolic links to files are followed, links to folders are not (no
/// cycles). Stops and returns false as soon as `each` does.
fn walk(root: &Path, dir: &Path, each: &mut dyn FnMut(Input) -> bool) -> Result<bool, Error> {
    let read = std::fs::read_dir(dir).map_err(|e| Error::Input {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut entries: Vec<_> = read.filter_map(|e| e.ok()).collect();
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        let path = e.path();
        let Ok(kind) = e.file_type() else { continue };
        if kind.is_dir() {
            if !walk(root, &path, each)? {
                return Ok(false);
            }
        } else if (kind.is_file() || (kind.is_symlink() && path.is_file()))
            && has_mesh_extension(&path)
        {
            let rel = path.strip_prefix(root).unwrap_or(&path);
            let input = Input {
                shown: rel.to_string_lossy().into_owned(),
                file: path.clone(),
            };
            if !each(input) {
                return Ok(false);
            }
        }
    }
    Ok(true)
}

/// Calls `each` on every input that `paths` name, in order; stops when `each` returns false.
/// A path that is neither a file, a folder nor a pattern is an error; a pattern that matches
/// nothing is not, and is passed to `unmatched` (for a warning).
pub fn for_each_input(
    paths: &[String],
    unmatched: &mut dyn FnMut(&str),
    each: &mut dyn FnMut(Input) -> bool,
) -> Result<(), Error> {
    for arg in paths {
        let p = Path::new(arg);
        if p.is_dir() {
            if !walk(p, p, each)? {
                return Ok(());
            }
        } else if p.is_file() {
            if !each(Input {
                file: p.to_path_buf(),
                shown: arg.clone(),
            }) {
                return Ok(());
            }
        } else if is_pattern(arg) {
            let matches = glob::glob(arg).map_err(|e| Error::Input {
                path: p.to_path_buf(),
                message: format!("bad pattern: {e}"),
            })?;
            let mut any = false;
            for m in matches.filter_map(|m| m.ok()) {
                any = true;
                if m.is_dir() {
                    if !walk(&m, &m, each)? {
                        return Ok(());
                    }
                } else if m.is_file()
                    && has_mesh_extension(&m)
                    && !each(Input {
                        shown: m.to_string_lossy().into_owned(),
                        file: m,
                    })
                {
                    return Ok(());
                }
            }
            if !any {
                unmatched(arg);
            }
        } else {
            return Err(Error::Input {
                path: p.to_path_buf(),
                message: "no such file or folder".into(),
            });
        }
    }
    Ok(())
}

/// Hex SHA-256 of a file's bytes (lower case, 64 digits).
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    use std::io::Read;
    let mut f = std::fs::File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
    }
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("shape-terra-inputs-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn list(paths: &[String]) -> (Vec<(String, PathBuf)>, Vec<String>) {
        let (mut got, mut unmatched) = (Vec::new(), Vec::new());
        for_each_input(paths, &mut |p| unmatched.push(p.to_string()), &mut |i| {
            got.push((i.shown, i.file));
            true
        })
        .unwrap();
        (got, unmatched)
    }

    #[test]
    fn folders_are_walked_in_name_order_by_extension_and_files_taken_as_named() {
        let d = scratch("walk");
        std::fs::create_dir_all(d.join("b")).unwrap();
        for f in ["b/z.STL", "a.obj", "notes.txt", "b/a.ply", "c.Dat"] {
            std::fs::write(d.join(f), "x").unwrap();
        }
        let root = d.to_string_lossy().into_owned();
        let (got, _) = list(std::slice::from_ref(&root));
        let shown: Vec<&str> = got.iter().map(|(s, _)| s.as_str()).collect();
        assert_eq!(shown, ["a.obj", "b/a.ply", "b/z.STL", "c.Dat"]);
        assert_eq!(got[1].1, d.join("b").join("a.ply"));
        // A file named explicitly is taken whatever its extension, under the name given.
        let txt = d.join("notes.txt").to_string_lossy().into_owned();
        let (got, _) = list(std::slice::from_ref(&txt));
        assert_eq!(got, vec![(txt.clone(), PathBuf::from(&txt))]);
        // A pattern matching nothing is reported, a missing path is an error.
        let pat = format!("{root}/*.off");
        let (got, unmatched) = list(std::slice::from_ref(&pat));
        assert!(got.is_empty());
        assert_eq!(unmatched, vec![pat]);
        let missing = format!("{root}/missing.stl");
        let e = for_each_input(&[missing], &mut |_| {}, &mut |_| true).unwrap_err();
        assert!(e.to_string().contains("no such file or folder"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn sha256_is_the_standard_digest() {
        let d = scratch("sha");
        std::fs::write(d.join("abc"), "abc").unwrap();
        assert_eq!(
            sha256_file(&d.join("abc")).unwrap(),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }
}
