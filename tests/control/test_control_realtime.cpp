// Real-time discipline of the control cycle: after construction, one cycle of every law with every
// friction handling (model state, the arm's joint observer, region detection, trajectory,
// controller) touches the heap zero times.
#include "singularis/control/controller.hpp"
#include "singularis/control/generator.hpp"
#include "singularis/control/joint_observer.hpp"
#include "singularis/control/regions.hpp"

#include <gtest/gtest.h>

#include "new_counter.hpp"

namespace singularis {
namespace {

TEST(RealTime, AControlCycleOfEveryLawDoesNotAllocate) {
  const Model model = buildModelFromUrdfFile(defaultUrdfPath());
  Data data(model);
  const int frame = model.frameIndex("flange");
  for (const auto kind : {SingularityModelKind::Puma, SingularityModelKind::Svd})
  for (const auto& name : controlLawNames())
  for (const auto& friction : frictionHandlingNames()) {
    SCOPED_TRACE(singularityModelName(kind));
    SCOPED_TRACE(friction);
    ControllerConfig cfg;
    ASSERT_TRUE(parseControlLaw(name, cfg.law));
    ASSERT_TRUE(parseFrictionHandling(friction, cfg.friction));
    OperationalSpaceController ctl(model, cfg);
    JointObserver observer(model, frictionFor(cfg));
    RegionDetectorConfig rcfg;
    rcfg.model = kind;
    auto detector = makeSingularityModel(model, rcfg);
    TrajectoryGenerator gen(replanConfigFor(cfg.law));
    ModelState ms(model.dof());
    RegionState rs;
    TaskReference ref;
    GeneratorStatus gs;
    ControllerStatus cs;
    VectorX q(6), qd(6), tau = VectorX::Zero(6);
    q << 0.43, 0.95, -2.45, 0.0, 0.05, 0.0;  // inside the wrist region
    qd << 0.01, 0.02, -0.02, 0.1, -0.05, 0.03;
    computeModelState(model, data, q, qd, frame, Vector3d::Zero(), ms);
    Move mv;
    mv.position = ms.X_WE.p + Vector3d(0, 0, 0.05);
    mv.orientation = Eigen::Quaterniond(ms.X_WE.R);
    mv.duration = 1.0;
    gen.start(0.0, ms.X_WE, {mv});
    const long before = testing::newCalls();
    Eigen::internal::set_is_malloc_allowed(false);
    for (int k = 0; k < 200; ++k) {
      q[4] = 0.05 + 0.001 * k;  // leaves the region on the way: exit handling runs too
      computeModelState(model, data, q, qd, frame, Vector3d::Zero(), ms);
      observer.update(k * 1e-3, tau, ms);  // the torque of the last cycle, as applied
      detector->update(ms, rs);
      gen.update(k * 1e-3, ms, rs, ref, gs);
      ctl.update(k * 1e-3, ms, rs, ref, tau, cs);
    }
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_EQ(testing::newCalls() - before, 0) << name;
    EXPECT_TRUE(tau.allFinite()) << name;
    EXPECT_TRUE(ms.observed) << name;
  }
}

}  // namespace
}  // namespace singularis
