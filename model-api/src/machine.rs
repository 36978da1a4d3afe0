//! The machine types: the code each plant declares in its `machine_type` output and the values
//! of the controller's `actuator` parameter, listed once.

use serde::{Deserialize, Serialize};

/// The name of the plant's constant output that declares its machine type, and of the
/// controller's input that reads it (connected by name like `y` and `mu`).
pub const MACHINE_TYPE_PORT: &str = "machine_type";

/// The drive of a testing machine; the code is what the FMUs carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MachineType {
    Hydraulic = 1,
    DcMotor = 2,
    LinearMotor = 3,
}

impl MachineType {
    /// Every machine type, in code order.
    pub const ALL: [MachineType; 3] = [
        MachineType::Hydraulic,
        MachineType::DcMotor,
        MachineType::LinearMotor,
    ];
    /// The smallest and largest code: the `actuator` parameter's range.
    pub const MIN_CODE: i32 = MachineType::Hydraulic as i32;
    pub const MAX_CODE: i32 = MachineType::LinearMotor as i32;

    pub const fn code(self) -> i32 {
        self as i32
    }

    pub fn from_code(code: i32) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.code() == code)
    }

    /// How the controller's messages and descriptions name it.
    pub const fn name(self) -> &'static str {
        match self {
            MachineType::Hydraulic => "hydraulic",
            MachineType::DcMotor => "DC motor",
            MachineType::LinearMotor => "linear motor",
        }
    }

    /// "1 = hydraulic, 2 = DC motor, 3 = linear motor": what a description or message lists.
    pub fn list() -> String {
        Self::ALL
            .iter()
            .map(|m| format!("{} = {}", m.code(), m.name()))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_contiguous_and_round_trip() {
        let codes: Vec<i32> = MachineType::ALL.iter().map(|m| m.code()).collect();
        assert_eq!(
            codes,
            (MachineType::MIN_CODE..=MachineType::MAX_CODE).collect::<Vec<_>>()
        );
        for m in MachineType::ALL {
            assert_eq!(MachineType::from_code(m.code()), Some(m));
        }
        assert_eq!(MachineType::from_code(0), None);
        assert_eq!(
            MachineType::list(),
            "1 = hydraulic, 2 = DC motor, 3 = linear motor"
        );
    }
}
