//! Any text, with or without `--set` overrides, either loads into a validated config or gives an
//! error; it never panics. A config that loads must round-trip and build a simulation.
#![no_main]
use libfuzzer_sys::fuzz_target;
use softrod::{Config, Simulation};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    // The first line, if it looks like `key=value`, is used as an override of the thesis config.
    let (first, rest) = text.split_once('\n').unwrap_or((text, ""));
    if first.contains('=') && !first.contains(':') {
        let base = Config::thesis().to_yaml();
        let _ = Config::from_yaml_with_overrides(&base, "fuzz", &[first.to_string()]);
    }
    if let Ok(cfg) = Config::from_yaml(rest, "fuzz") {
        let again = Config::from_yaml(&cfg.to_yaml(), "round trip").expect("a valid config round-trips");
        assert_eq!(again, cfg);
        if cfg.rod.n_elements <= 200 {
            let _ = Simulation::new(&cfg).expect("a validated config builds");
        }
    }
});
