//! Root package of the workspace: the integration tests (`tests/`) and benchmarks (`benches/`)
//! live here, and so does the in-process reference loop they compare the FMI path against.

/// Every model of the project, in catalogue order (the controller, then
/// [`plant_physics::visit_plants`]): the one list the XML writer and the tests follow.
pub fn visit_models(visitor: &mut impl model_api::ModelVisitor) {
    visitor.visit::<controller_model::Controller>();
    plant_physics::visit_plants(visitor);
}

pub mod in_process {
    //! A scenario stepped in-process: the controller and a plant model called directly
    //! instead of through FMI, in the master's Gauss-Seidel order. The plant's `y`, `mu` and
    //! `u` are found in its variable table by name, as a master finds them.

    use controller_model::Controller;
    use model_api::{Access, Model, ModelEnv, ModelError};
    use plant_physics::HydraulicPlant;

    /// The paper's loop: controller and servo-hydraulic plant with their default parameters.
    pub type PaperLoop = ClosedLoop<HydraulicPlant>;

    /// A real output's getter from a model's variable table.
    fn real_getter<P: Model>(name: &str) -> Result<fn(&P) -> f64, ModelError> {
        P::variables()
            .iter()
            .find(|v| v.name == name)
            .and_then(|v| match v.access {
                Access::Real { get, .. } => Some(get),
                _ => None,
            })
            .ok_or_else(|| ModelError::InvalidParameter {
                name: name.into(),
                reason: format!("{} has no real variable {name}", P::info().model_identifier),
            })
    }

    fn real_setter<P: Model>(name: &str) -> Result<fn(&mut P, f64), ModelError> {
        P::variables()
            .iter()
            .find(|v| v.name == name)
            .and_then(|v| match v.access {
                Access::Real { set, .. } => set,
                _ => None,
            })
            .ok_or_else(|| ModelError::InvalidParameter {
                name: name.into(),
                reason: format!("{} has no settable real {name}", P::info().model_identifier),
            })
    }

    /// Controller and plant, coupled y, mu -> controller -> u -> plant.
    #[derive(Debug, Clone)]
    pub struct ClosedLoop<P: Model> {
        pub controller: Controller,
        pub plant: P,
        pub step_s: f64,
        pub steps: u64,
        y: fn(&P) -> f64,
        mu: fn(&P) -> f64,
        set_u: fn(&mut P, f64),
    }

    impl<P: Model> ClosedLoop<P> {
        /// Both models at their defaults (the paper scenario), the controller's `actuator` set
        /// to `actuator`.
        pub fn with_actuator(step_s: f64, actuator: i32) -> Result<Self, ModelError> {
            Self::configured(step_s, |c, _| c.params.actuator = actuator)
        }

        /// Both models at their defaults, then changed by `configure`, then initialized.
        pub fn configured(
            step_s: f64,
            configure: impl FnOnce(&mut Controller, &mut P),
        ) -> Result<Self, ModelError> {
            let env = ModelEnv::default();
            let mut controller = Controller::new(&env);
            let mut plant = P::new(&env);
            configure(&mut controller, &mut plant);
            controller.initialize(0.0)?;
            plant.initialize(0.0)?;
            Ok(Self {
                controller,
                plant,
                step_s,
                steps: 0,
                y: real_getter::<P>("y")?,
                mu: real_getter::<P>("mu")?,
                set_u: real_setter::<P>("u")?,
            })
        }

        /// The plant's measured force y at the current point, N.
        pub fn force_n(&self) -> f64 {
            (self.y)(&self.plant)
        }

        /// Propagate y, mu -> controller -> u -> plant, then step both.
        pub fn step(&mut self) -> Result<(), ModelError> {
            let t = self.steps as f64 * self.step_s;
            self.controller.y = (self.y)(&self.plant);
            self.controller.mu = (self.mu)(&self.plant);
            self.controller.update_outputs(t);
            (self.set_u)(&mut self.plant, self.controller.control());
            self.controller.do_step(t, self.step_s)?;
            self.plant.do_step(t, self.step_s)?;
            self.steps += 1;
            Ok(())
        }
    }

    impl ClosedLoop<HydraulicPlant> {
        /// The paper's Fig. 3 scenario on the servo-hydraulic machine.
        pub fn new(step_s: f64) -> Result<Self, ModelError> {
            Self::with_actuator(step_s, controller_model::ACTUATOR_HYDRAULIC)
        }
    }
}
