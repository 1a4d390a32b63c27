// The particle controller of seed 001 closed around Pinocchio's forward dynamics (no Python, no MuJoCo): a robot from
// URDF, an HMM over [angles, torques] from a model file, a whiteboard as a penalty contact (spring-damper along its
// normal, Coulomb-free) at the pen tip, semi-implicit Euler at 1 kHz, references every 100 ms, seed 001 eq. 11 every
// tick.
//   hmmotion_particle_control hmm_<motion>.json controller_<motion>.json [board_x (m)] [duration (s)] [particles]
//                             [selection|gentle|literal]
// Both files are written by python/hmmotion/experiments/smc_drawing.py: the HMM, and the controller settings it used
// (start pose, desired-force profile over the states, gains, weighting). The board is vertical with its face at
// x = board_x (default: the experiment's moved board) and its normal -x (towards the robot). Prints the force and the
// tip every 0.5 s and a summary: contact force mean / std, fraction of contact time within 1 N of 10 N, first contact,
// the peak force in the first 0.3 s of contact and the time above 15 N (issue 21). "gentle" adds the impact-aware
// approach (told this board's stiffness, k_contact below, damping ratio 1), hold-until-contact and the gentle release
// (the controller file's "impact_aware" release_force_time, default 0.3 s) to the selection, and the file's
// "impact_aware" correction_iterations and depth_gravity (the exact depth correction and the depth-corrected
// gravity; off when the file has none).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "hmmotion/control/particle_controller.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/io/json.hpp"
#include "hmmotion/robot/dynamics.hpp"
#include "hmmotion/robot/kinematics.hpp"

using namespace hmmotion;
using namespace hmmotion::control;
using namespace hmmotion::robot;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: %s hmm.json controller.json [board_x] [duration] [particles] [selection|gentle|literal]\n",
                 argv[0]);
    return 2;
  }
  const std::string urdf =
      std::string(HMMOTION_CMEEL_PREFIX) + "/share/example-robot-data/robots/panda_description/urdf/panda.urdf";
  try {
    const io::json::object cfg = io::read_json_file(argv[2]).as_object();
    const std::string origin = argv[2];
    const double board_x =
        argc > 3 ? std::atof(argv[3]) : io::get_double(io::get(cfg, "moved_board_x", origin), "moved_board_x");
    const double duration = argc > 4 ? std::atof(argv[4]) : 8.0;
    const Index n_particles = argc > 5 ? std::atol(argv[5]) : 1000;
    RobotOptions o;
    o.locked_joints = {"panda_finger_joint1", "panda_finger_joint2"};
    const Robot robot(urdf, o);
    RobotWorkspace rws(robot);
    const Index tip = robot.frame_id("panda_hand_tcp");
    const io::HMMFile file = io::load_hmm(argv[1]);
    const Index n = robot.nv();

    // F_des: the board pushes back along its normal (-x) with 10 N
    ParticleSettings s;
    s.n_particles = n_particles;
    s.dt = 0.1;
    s.frame = tip;
    s.wrench = Vector6::Zero();
    s.wrench[0] = -10.0;
    s.seed = 1;
    s.wrench_profile = io::get_vector(io::get(cfg, "wrench_profile", origin), "wrench_profile", file.model.n_states());
    s.torque_noise = Vector::Constant(n, io::get_double(io::get(cfg, "torque_noise", origin), "torque_noise"));
    s.weighting = io::get_string(io::get(cfg, "weighting", origin), "weighting") == "conditional"
                      ? Weighting::Conditional
                      : Weighting::Joint;
    CommandGains g;
    g.kp = io::get_vector(io::get(cfg, "kp", origin), "kp", n);
    g.kd = io::get_vector(io::get(cfg, "kd", origin), "kd", n);
    g.w_theta = Vector::Constant(n, io::get_double(io::get(cfg, "w_theta", origin), "w_theta"));
    g.dt = 0.1;
    ParticleController ctl(file.model, robot, s, g);
    // seed 001 eq. 11 with the contact-normal selection (contact_selection.hpp) when the controller file asks for it,
    // unless the 6th argument says "literal"
    const std::string mode = argc > 6 ? argv[6] : (cfg.contains("normal_selection") ? "selection" : "literal");
    if (mode != "selection" && mode != "gentle" && mode != "literal") {
      std::fprintf(stderr, "mode: expected \"selection\", \"gentle\" or \"literal\", got \"%s\"\n", mode.c_str());
      return 2;
    }
    const double k_contact = 2e4, d_contact = 150.0;  // the penalty board: N/m, N s/m
    if (mode != "literal") {
      ContactSelectionSettings cs;
      if (cfg.contains("normal_selection")) {
        const io::json::value& selv = io::get(cfg, "normal_selection", origin);
        if (!selv.is_object())
          throw hmmotion::InvalidArgument("normal_selection", "expected an object {damping, switch_time}");
        const io::json::object& sel = selv.as_object();
        cs.damping = io::get_double(io::get(sel, "damping", origin), "normal_selection.damping");
        cs.switch_time = io::get_double(io::get(sel, "switch_time", origin), "normal_selection.switch_time");
        if (sel.contains("release_time"))
          cs.release_time = io::get_double(sel.at("release_time"), "normal_selection.release_time");
      }
      if (mode == "gentle") {
        // this board's own stiffness and the rigid-board damping ratio 1 (the controller file's ratio is tuned for
        // MuJoCo's soft contact, which damps part of the impact itself; docs/notes/control.md)
        cs.contact_stiffness = k_contact;
        cs.damping_ratio = 1.0;
        cs.release_force_time = 0.3;
        cs.hold_until_contact = true;
        if (cfg.contains("impact_aware") && cfg.at("impact_aware").is_object()) {
          const io::json::object& ia = cfg.at("impact_aware").as_object();
          if (ia.contains("release_force_time"))
            cs.release_force_time = io::get_double(ia.at("release_force_time"), "impact_aware.release_force_time");
          // the exact depth correction and the depth-corrected gravity (issue 21; absent from older files: off)
          if (ia.contains("correction_iterations"))
            cs.correction_iterations = static_cast<int>(
                io::get_int(ia.at("correction_iterations"), "impact_aware.correction_iterations", 0, 10));
          if (ia.contains("depth_gravity") && ia.at("depth_gravity").is_bool())
            cs.depth_gravity = ia.at("depth_gravity").as_bool();
        }
      }
      ctl.enable_contact_selection(cs);
      // the extended seed 001 eq. 11 of the experiment also compensates gravity in the PD term
      ctl.set_pd_gravity(cfg.contains("pd_gravity") && cfg.at("pd_gravity").is_bool() &&
                         cfg.at("pd_gravity").as_bool());
    }
    std::printf("seed 001 eq. 11 %s%s\n",
                mode == "literal"  ? "as printed"
                : ctl.pd_gravity() ? "extended: contact-normal selection, PD gravity compensation"
                                   : "with the contact-normal selection",
                mode == "gentle" ? ", impact-aware approach and gentle release" : "");

    // start at rest at the demonstrations' start pose
    Vector q = io::get_vector(io::get(cfg, "q_home", origin), "q_home", n), v = Vector::Zero(n);
    ctl.reset(q, 1);
    const double h = 1e-3;
    constexpr double kTipRadius = 0.005;  // the pen tip is a 5 mm sphere around the tool frame, as in the experiment
    const Vector& lo = robot.lower_position_limit();
    const Vector& hi = robot.upper_position_limit();
    const Vector& effort = robot.effort_limit();
    std::vector<double> forces;
    double first_contact = -1.0, peak = 0.0, above = 0.0;
    std::printf("board face at x = %.3f m, %ld particles, %.1f s at 1 kHz (Pinocchio ABA, penalty contact)\n", board_x,
                static_cast<long>(n_particles), duration);
    std::printf("%6s %9s %8s %8s %8s %6s\n", "t (s)", "force (N)", "x (m)", "y (m)", "z (m)", "ess");
    const int ticks = static_cast<int>(std::lround(duration / h));
    for (int k = 0; k < ticks; ++k) {
      const double t = k * h;
      Vector tau = ctl.command(t, q, v).cwiseMax(-effort).cwiseMin(effort);
      // contact: penetration of the tip past the board face, force along the normal (-x) on the robot
      const FramePose& pose = frame_pose(robot, rws, q, tip);
      const double pen = pose.position.x() + kTipRadius - board_x;
      Vector6 w = Vector6::Zero();
      double f = 0.0;
      if (pen > 0) {
        const Matrix& J = frame_jacobian(robot, rws, q, tip);
        const double xdot = J.row(0).dot(v);
        f = std::max(0.0, k_contact * pen + d_contact * xdot);
        w[0] = -f;
        if (first_contact < 0) first_contact = t;
        forces.push_back(f);
        if (t < first_contact + 0.3) peak = std::max(peak, f);
        if (f > 15.0) above += h;
      }
      const Vector& acc = forward_dynamics(robot, rws, q, v, tau, tip, w);
      v += h * acc;
      q += h * v;
      q = q.cwiseMax(lo).cwiseMin(hi);
      if (k % 500 == 0)
        std::printf("%6.2f %9.2f %8.3f %8.3f %8.3f %6.1f\n", t, f, pose.position.x(), pose.position.y(),
                    pose.position.z(), ctl.result().ess);
    }
    double mean = 0, sq = 0, within = 0;
    for (double f : forces) {
      mean += f;
      within += std::abs(f - 10.0) <= 1.0;
    }
    const double nf = forces.empty() ? 1.0 : static_cast<double>(forces.size());
    mean /= nf;
    for (double f : forces) sq += (f - mean) * (f - mean);
    std::printf("contact time %.2f s, first contact %.2f s, force mean %.2f N, std %.2f N, within 1 N of 10 N %.0f%%\n",
                forces.size() * h, first_contact, mean, std::sqrt(sq / nf), 100.0 * within / nf);
    std::printf("peak force in the first 0.3 s of contact %.2f N, time above 15 N %.0f ms\n", peak, 1000.0 * above);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
