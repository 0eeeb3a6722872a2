//! `mosig cycles` (being built).

pub fn run(_args: &[String]) -> Result<(), String> {
    Err("not built yet".into())
}
