//! No input makes the front end panic: every line-prefix of `ontology.sec` and a few thousand
//! seeded byte mutations of it give a clean result or diagnostics.

fn compile(text: &str) {
    // Every outcome is fine except a panic, which fails the test by itself; the report must
    // also render, since that is what users see.
    if let Err(report) = secc::compile_str(text, "mutant.sec") {
        assert!(
            !report.diagnostics.is_empty(),
            "an error without a diagnostic"
        );
        let _ = secc::check::render::human_with(&report, false, 80);
    }
}

/// splitmix64: a fixed, dependency-free PRNG so every run tests the same mutants.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn source() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/ontology.sec"))
        .expect("ontology.sec")
}

#[test]
fn every_line_prefix() {
    let text = source();
    let mut end = 0;
    for line in text.split_inclusive('\n') {
        end += line.len();
        compile(&text[..end]);
        // Cut inside the line too, where most half-typed tokens are.
        let mid = end - line.len() / 2;
        if text.is_char_boundary(mid) {
            compile(&text[..mid]);
        }
    }
}

#[test]
fn seeded_byte_mutations() {
    let text = source().into_bytes();
    let alphabet = b"TNA{}()/,:=!*\"\n #xX_";
    let mut rng = Rng(0x5EC_C0DE);
    for _ in 0..3000 {
        let mut bytes = text.clone();
        for _ in 0..1 + rng.below(4) {
            let at = rng.below(bytes.len());
            match rng.below(3) {
                0 => bytes[at] = alphabet[rng.below(alphabet.len())],
                1 => {
                    bytes.remove(at);
                }
                _ => bytes.insert(at, alphabet[rng.below(alphabet.len())]),
            }
        }
        compile(&String::from_utf8_lossy(&bytes));
    }
}
