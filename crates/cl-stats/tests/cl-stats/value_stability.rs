//! Fixed seed, fixed first draws: any change to how the draws consume the random stream, or to their
//! arithmetic, shows up here.
//!
//! Every case starts from `Xoshiro256PlusPlus::seed_from_u64(2005)` and pins its first four draws.
//! The comparison allows a relative difference of 10⁻¹³, so that last-bit differences of the
//! platform's `ln`, `ln_1p` and `powf` do not fail the test; any change of algorithm does.

use cl_stats::{sample_chi_squared, sample_dispersion, sample_mean, sample_student_t};
use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;

/// The seed of every case.
const SEED: u64 = 2005;

fn rng() -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(SEED)
}

fn check(what: &str, got: &[f64], expect: &[f64]) {
    assert_eq!(got.len(), expect.len());
    for (i, (&g, &e)) in got.iter().zip(expect).enumerate() {
        assert!(
            approx::relative_eq!(g, e, max_relative = 1e-13, epsilon = 0.0),
            "{what}, draw {i}: got {g:?}, expected {e:?}"
        );
    }
}

#[test]
fn chi_squared_first_draws() {
    let cases: [(f64, [f64; 4]); 6] = [
        (
            0.5,
            [
                0.00011807068162871666,
                0.0010850739020875372,
                0.6047477401495875,
                0.0006086410662384659,
            ],
        ),
        (
            1.0,
            [
                0.6041600013934432,
                0.4539324532053337,
                1.5181955349144622,
                3.9372358837846457,
            ],
        ),
        (
            1.5,
            [
                0.07923630545944549,
                0.34043087804242117,
                3.05634556601378,
                0.05203389163665384,
            ],
        ),
        (
            4.0,
            [
                1.7022408279934302,
                1.0567310283199696,
                5.833596005478018,
                4.078614397414561,
            ],
        ),
        (
            19.0,
            [
                14.017969716297998,
                11.838653262019927,
                23.57597875616828,
                20.013900743215856,
            ],
        ),
        (
            999.0,
            [
                964.0026316118876,
                944.2817424654945,
                1034.2484911897218,
                1010.4225267836963,
            ],
        ),
    ];
    for (f, expect) in cases {
        let mut r = rng();
        let got: Vec<f64> = (0..4)
            .map(|_| sample_chi_squared(f, &mut r).unwrap())
            .collect();
        check(&format!("chi-squared f = {f}"), &got, &expect);
    }
}

#[test]
fn student_t_first_draws() {
    let cases: [(f64, [f64; 4]); 6] = [
        (
            0.5,
            [
                -9.10607238739802,
                0.8768908388439582,
                -54.50871321047819,
                348.35887373066646,
            ],
        ),
        (
            1.0,
            [
                -1.1536667291764036,
                -0.6209664516564888,
                1.4526746184354073,
                0.2671230154497154,
            ],
        ),
        (
            1.5,
            [
                -2.2740727205976077,
                0.6955480747991593,
                -10.210900138932432,
                2.2817161355768194,
            ],
        ),
        (
            4.0,
            [
                -1.1341361051111933,
                -1.6430755690743264,
                0.20859130773027937,
                -0.7410808978035975,
            ],
        ),
        (
            19.0,
            [
                -0.8882598751702877,
                -1.781302395801555,
                0.2342334839303795,
                -0.32187563229647376,
            ],
        ),
        (
            999.0,
            [
                -0.7894095119342238,
                -1.9501410015728715,
                0.26358054999223535,
                -0.22479775184305667,
            ],
        ),
    ];
    for (f, expect) in cases {
        let mut r = rng();
        let got: Vec<f64> = (0..4)
            .map(|_| sample_student_t(f, &mut r).unwrap())
            .collect();
        check(&format!("Student-t f = {f}"), &got, &expect);
    }
}

#[test]
fn dispersion_first_draws() {
    // e² = 0.04, so the draws scatter around σ = 0.2.
    let cases: [(u64, [f64; 4]); 5] = [
        (
            2,
            [
                0.2573084277009633,
                0.2968481721752934,
                0.16231779737343568,
                0.10079390667567928,
            ],
        ),
        (
            5,
            [
                0.3065840026641267,
                0.38911481074824816,
                0.1656120055703663,
                0.19806314341246917,
            ],
        ),
        (
            20,
            [
                0.23284356361129538,
                0.2533702650347738,
                0.17954442744358587,
                0.19486817834642187,
            ],
        ),
        (
            100,
            [
                0.21233629794653255,
                0.21969397546895106,
                0.1898243103069465,
                0.19688170232094054,
            ],
        ),
        (
            1000,
            [
                0.20359805745120416,
                0.20571309741914506,
                0.19656233011695173,
                0.19886631658360943,
            ],
        ),
    ];
    for (n, expect) in cases {
        let mut r = rng();
        let got: Vec<f64> = (0..4)
            .map(|_| sample_dispersion(0.04, n, &mut r).unwrap().unwrap())
            .collect();
        check(&format!("dispersion n = {n}"), &got, &expect);
    }
}

#[test]
fn mean_first_draws() {
    // q = −0.5, e² = 0.04.
    let cases: [(u64, [f64; 4]); 5] = [
        (
            2,
            [
                -0.6631531134859878,
                -0.5878179177711303,
                -0.2945607852893486,
                -0.46222310087290147,
            ],
        ),
        (
            5,
            [
                -0.601440217070619,
                -0.6469611465847738,
                -0.48134302625598074,
                -0.5662842905726168,
            ],
        ),
        (
            20,
            [
                -0.5397241892513248,
                -0.5796622649099102,
                -0.4895247601465013,
                -0.5143947158823129,
            ],
        ),
        (
            100,
            [
                -0.5163787011687461,
                -0.5376658305184533,
                -0.49495938953935026,
                -0.5050264158486646,
            ],
        ),
        (
            1000,
            [
                -0.5049926641286281,
                -0.5123337746469045,
                -0.49833297023020934,
                -0.5014217458174187,
            ],
        ),
    ];
    for (n, expect) in cases {
        let mut r = rng();
        let got: Vec<f64> = (0..4)
            .map(|_| sample_mean(-0.5, 0.04, n, &mut r).unwrap().unwrap())
            .collect();
        check(&format!("mean n = {n}"), &got, &expect);
    }
}

#[test]
fn estimate_methods_draw_the_same_values_as_the_free_functions() {
    for n in [2u32, 5, 20, 100, 1000] {
        let est = cl_stats::Estimate::from_parts(-0.5, 0.04, n).unwrap();
        let (mut a, mut b) = (rng(), rng());
        for _ in 0..4 {
            assert_eq!(
                est.sample_dispersion(&mut a),
                sample_dispersion(0.04, u64::from(n), &mut b).unwrap()
            );
            assert_eq!(
                est.sample_mean(&mut a),
                sample_mean(-0.5, 0.04, u64::from(n), &mut b).unwrap()
            );
        }
    }
}
