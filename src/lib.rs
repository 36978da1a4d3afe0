//! Root package of the workspace: the integration tests (`tests/`) and benchmarks (`benches/`)
//! live here, and so does the in-process reference loop they compare the FMI path against.

pub mod in_process {
    //! The paper scenario stepped in-process: the same controller and plant models, called
    //! directly instead of through FMI, in the master's Gauss-Seidel order.

    use controller_model::Controller;
    use model_api::{Model, ModelEnv, ModelError};
    use plant_physics::HydraulicPlant;

    /// Controller and servo-hydraulic plant with their default (paper) parameters.
    #[derive(Debug, Clone)]
    pub struct PaperLoop {
        pub controller: Controller,
        pub plant: HydraulicPlant,
        pub step_s: f64,
        pub steps: u64,
    }

    impl PaperLoop {
        pub fn new(step_s: f64) -> Result<Self, ModelError> {
            let env = ModelEnv::default();
            let mut controller = Controller::new(&env);
            let mut plant = HydraulicPlant::new(&env);
            controller.initialize(0.0)?;
            plant.initialize(0.0)?;
            Ok(Self {
                controller,
                plant,
                step_s,
                steps: 0,
            })
        }

        /// Propagate y, mu -> controller -> u -> plant, then step both.
        pub fn step(&mut self) -> Result<(), ModelError> {
            let t = self.steps as f64 * self.step_s;
            self.controller.y = self.plant.force_n();
            self.controller.mu = self.plant.hydraulic_force_n();
            self.controller.update_outputs();
            self.plant.u = self.controller.control();
            self.controller.do_step(t, self.step_s)?;
            self.plant.do_step(t, self.step_s)?;
            self.steps += 1;
            Ok(())
        }
    }
}
