//! A well-conditioned 6x6 matrix (condition number about 12) met in a min-c2 solve, on which the
//! Jacobi SVD once failed to converge: its stopping test asked for |gamma| <= eps sqrt(alpha beta),
//! which the rounding error of the computed inner product can keep out of reach.

use core::ffi::c_char;
use gimbal_blas::dgesdd_;

const A: [f64; 36] = [
    0.009367900060400423,
    -0.0019614419190715653,
    -1.479553249061667e-5,
    -2.3920065193947915e-5,
    -0.00011270381302702492,
    2.403512016923965e-6,
    0.006840286054283176,
    0.021742851454493207,
    -0.00034815239139170627,
    -0.0006186306532854846,
    -0.0025332324273677305,
    1.089130585011016e-5,
    3.0670481491630464e-5,
    0.00010729124528933393,
    0.009266220384765177,
    -0.0015977280789078586,
    0.0001981372794668047,
    -0.0007841406875304977,
    0.0001910566515498324,
    0.0005175535433151222,
    -0.001724485170953586,
    -0.0011342475856195423,
    0.002108738100740806,
    -0.008392746703352223,
    0.011161302541627945,
    0.025820016031592993,
    0.00029582890084890436,
    0.0005164554958922181,
    0.002172115364469997,
    -1.6789069768739978e-5,
    7.845654062806355e-5,
    0.00020026113677848928,
    0.0016412898809932924,
    0.009118191654870579,
    -0.0012676323965097065,
    0.005026827376477233,
];

#[test]
fn dgesdd_converges_on_a_well_conditioned_6x6() {
    let n = 6i32;
    let mut a = A;
    let (mut s, mut u, mut vt) = ([0.0; 6], [0.0; 36], [0.0; 36]);
    let mut iwork = [0i32; 48];
    let mut work = vec![0.0; 1];
    let mut info = 0;
    let jobz = b'S' as c_char;
    for query in [true, false] {
        let lwork = if query { -1 } else { work[0] as i32 };
        if !query {
            work.resize(lwork as usize, 0.0);
        }
        unsafe {
            dgesdd_(
                &jobz,
                &n,
                &n,
                a.as_mut_ptr(),
                &n,
                s.as_mut_ptr(),
                u.as_mut_ptr(),
                &n,
                vt.as_mut_ptr(),
                &n,
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                &mut info,
            )
        };
        assert_eq!(info, 0, "dgesdd info (query = {query})");
    }
    // U diag(s) V' must reproduce A.
    let scale = A.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for i in 0..6 {
        for j in 0..6 {
            let r: f64 = (0..6).map(|k| u[i + 6 * k] * s[k] * vt[k + 6 * j]).sum();
            assert!((r - A[i + 6 * j]).abs() < 1e-13 * scale, "entry ({i},{j}): {r} vs {}", A[i + 6 * j]);
        }
    }
    assert!(s.windows(2).all(|w| w[0] >= w[1]) && s[5] > 0.0, "{s:?}");
}
