//! Control laws for flexible-link arms, one module per paper.
//!
//! - [`deluca_siciliano`]: joint PD + constant gravity feedforward for flexible arms under
//!   gravity, its nonlinear variant, and the tip set point of eq. 31 (De Luca–Siciliano 1993,
//!   seed 001);
//! - [`cheong_chung_youm`]: Cartesian nonlinear PD with the vector saturation of the
//!   real-minus-rigid tip error, for regulation and tracking (Cheong–Chung–Youm, seed 000).

pub mod cheong_chung_youm;
pub mod deluca_siciliano;
