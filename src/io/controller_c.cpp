// The C API of nhtrack::Controller (include/nhtrack/controller.h): a handle around the C++
// object; every exception stops here and becomes a status and a message.
#include "nhtrack/controller.h"

#include <cstring>
#include <exception>
#include <new>
#include <string>

#include "nhtrack/controller.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"

struct nhtrack_controller {
  explicit nhtrack_controller(const nhtrack::Scenario& sc) : c(sc) {}
  nhtrack::Controller c;
  nhtrack::ControllerOutput out;  // caller-independent output storage (update allocates nothing)
  std::string error;
};

namespace {

void copy_message(const std::string& s, char* msg, std::size_t size) {
  if (!msg || size == 0) return;
  const std::size_t n = std::min(s.size(), size - 1);
  std::memcpy(msg, s.data(), n);
  msg[n] = '\0';
}

template <class F>
nhtrack_status create(F&& load, nhtrack_controller** out, char* msg, std::size_t size) {
  if (out) *out = nullptr;
  copy_message("", msg, size);
  if (!out) {
    copy_message("out: (null): must point to a handle", msg, size);
    return NHTRACK_INVALID_INPUT;
  }
  try {
    *out = new nhtrack_controller(load());
    return NHTRACK_OK;
  } catch (const nhtrack::InvalidInput& e) {
    copy_message(e.what(), msg, size);
    return NHTRACK_INVALID_INPUT;
  } catch (const std::bad_alloc&) {
    copy_message("out of memory", msg, size);
  } catch (const std::exception& e) {
    copy_message(std::string("internal error: ") + e.what(), msg, size);
  } catch (...) {
    copy_message("internal error: unknown exception", msg, size);
  }
  return NHTRACK_INTERNAL_ERROR;
}

nhtrack_status bad_argument(const nhtrack_controller* c, const char* what) {
  try {
    if (c) const_cast<nhtrack_controller*>(c)->error = what;
  } catch (...) {  // out of memory for the message: the status still says it
  }
  return NHTRACK_INVALID_INPUT;
}

// f() with every exception stopped here: InvalidInput -> its status, anything else internal
template <class F>
nhtrack_status guarded(nhtrack_controller* c, F&& f) {
  try {
    return f();
  } catch (const nhtrack::InvalidInput& e) {
    try {
      c->error = e.what();
    } catch (...) {
    }
    return NHTRACK_INVALID_INPUT;
  } catch (const std::exception& e) {
    try {
      c->error = std::string("internal error: ") + e.what();
    } catch (...) {
    }
  } catch (...) {
  }
  return NHTRACK_INTERNAL_ERROR;
}

}  // namespace

extern "C" {

nhtrack_status nhtrack_controller_create_from_file(const char* path, nhtrack_controller** out,
                                                   char* msg, size_t msg_size) {
  if (!path) {
    copy_message("path: (null): must be a scenario file", msg, msg_size);
    if (out) *out = nullptr;
    return NHTRACK_INVALID_INPUT;
  }
  return create([&] { return nhtrack::load_scenario_file(path); }, out, msg, msg_size);
}

nhtrack_status nhtrack_controller_create_from_yaml(const char* yaml, const char* source,
                                                   nhtrack_controller** out, char* msg,
                                                   size_t msg_size) {
  if (!yaml) {
    copy_message("yaml: (null): must be the text of a scenario", msg, msg_size);
    if (out) *out = nullptr;
    return NHTRACK_INVALID_INPUT;
  }
  const std::string src = source ? source : "(text)";
  return create([&] { return nhtrack::load_scenario_text(yaml, src, {}); }, out, msg, msg_size);
}

void nhtrack_controller_destroy(nhtrack_controller* c) { delete c; }

nhtrack_status nhtrack_controller_update(nhtrack_controller* c, const nhtrack_measurement* m,
                                         nhtrack_command* out) {
  if (!c) return NHTRACK_INVALID_INPUT;
  if (!m || !out) return bad_argument(c, "measurement, command: (null): must point to structs");
  const nhtrack::Status st =
      c->c.update({m->t_s, {m->x_m, m->y_m, m->theta_rad}, {m->v_m_per_s, m->w_rad_per_s}}, c->out);
  out->right_n_m = c->out.wheels.right_n_m;
  out->left_n_m = c->out.wheels.left_n_m;
  out->saturated = c->out.saturated ? 1 : 0;
  if (st != nhtrack::Status::kOk) {
    out->x_e_m = out->y_e_m = out->theta_e_rad = 0.0;
    // the message is built only on the failure path (update itself allocates nothing)
    const nhtrack_status bad = guarded(c, [&] {
      c->error = "measurement: t_s = " + nhtrack::format_number(m->t_s) +
                 ": must be finite, with t_s after the last update's " +
                 nhtrack::format_number(c->c.state().t_last_s) +
                 " s (the command is zero torque; the state is unchanged)";
      return NHTRACK_INVALID_MEASUREMENT;
    });
    return bad == NHTRACK_INTERNAL_ERROR ? NHTRACK_INVALID_MEASUREMENT : bad;
  }
  out->x_e_m = c->out.believed_error.x_e;
  out->y_e_m = c->out.believed_error.y_e;
  out->theta_e_rad = c->out.believed_error.theta_e;
  if (!c->error.empty()) c->error.clear();
  return NHTRACK_OK;
}

nhtrack_status nhtrack_controller_get_estimates(const nhtrack_controller* c, nhtrack_estimates* out) {
  if (!c) return NHTRACK_INVALID_INPUT;
  if (!out) return bad_argument(c, "estimates: (null): must point to a struct");
  for (int i = 0; i < 4; ++i) {
    out->theta_hat[i] = c->c.state().theta_hat(i);
    out->tau_m_hat[i] = c->c.state().tau_m_hat(i);
  }
  return NHTRACK_OK;
}

nhtrack_status nhtrack_controller_set_estimates(nhtrack_controller* c, const nhtrack_estimates* e) {
  if (!c) return NHTRACK_INVALID_INPUT;
  if (!e) return bad_argument(c, "estimates: (null): must point to a struct");
  return guarded(c, [&] {
    nhtrack::ControllerState s;  // a new run: its next update is a first one
    for (int i = 0; i < 4; ++i) {
      s.theta_hat(i) = e->theta_hat[i];
      s.tau_m_hat(i) = e->tau_m_hat[i];
    }
    c->c.set_state(s);
    c->error.clear();
    return NHTRACK_OK;
  });
}

size_t nhtrack_controller_state_text(const nhtrack_controller* c, char* buf, size_t size) {
  if (!c) return 0;
  try {
    const std::string s = nhtrack::format_controller_state(c->c.state());
    copy_message(s, buf, size);
    return s.size();
  } catch (...) {
    copy_message("", buf, size);
    return 0;
  }
}

nhtrack_status nhtrack_controller_set_state_text(nhtrack_controller* c, const char* text) {
  if (!c) return NHTRACK_INVALID_INPUT;
  if (!text) return bad_argument(c, "text: (null): must be a state's text");
  return guarded(c, [&] {
    c->c.set_state(nhtrack::parse_controller_state(text, "state"));
    c->error.clear();
    return NHTRACK_OK;
  });
}

const char* nhtrack_controller_last_error(const nhtrack_controller* c) {
  return c ? c->error.c_str() : "controller: (null): no handle";
}

}  // extern "C"
