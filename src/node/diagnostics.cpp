// diagnostics.cpp - /diagnostics (the class: ros_bridge.h).
#include "ros_bridge.h"

namespace maglev {

// ---- /diagnostics ------------------------------------------------------------------------
// Levels: ERROR when the bench cannot do its job (a latched fault, a backend fault, the
// loop far off its rate); WARN when it does it with less margin (overruns, a sensor left
// out, currents at their limits, frames refused, no real-time scheduling); OK otherwise.

void Bench::on_diag_timer(const ros::WallTimerEvent &e)
{
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	Diag &d = diag_s_;
	maglev_snapshot s;
	if (!snapshot(&s))
		return;
	d.have_prev = d.s.cycle > 0;
	d.prev = d.s;
	d.s = s;
	d.can_prev = d.can;
	if (bench_.can)
		hw_socketcan_stats(bench_.can, &d.can);
	d.period_s = (e.current_real - e.last_real).toSec();
	if (diag_)
		diag_->force_update();
}

// The five parts' health is the application layer's (health.h); the node copies it.
struct health_input Bench::health_input_of(struct rec_stats *rs) const
{
	const Diag &d = diag_s_;
	struct health_input in = {};
	in.bench = &bench_;
	in.s = &d.s;
	in.prev = d.have_prev ? &d.prev : nullptr;
	in.can = bench_.can ? &d.can : nullptr;
	in.can_prev = bench_.can && d.have_prev ? &d.can_prev : nullptr;
	if (rs && rec_) {
		rec_get_stats(rec_, rs);
		in.rec = rs;
	}
	in.injected = bench_.can ? nullptr : &sim_faults_;
	in.node_goals_rejected = node_goals_rejected_;
	return in;
}

namespace {
void copy_health(const struct health_status &h, diagnostic_updater::DiagnosticStatusWrapper &st)
{
	using D = diagnostic_msgs::DiagnosticStatus;
	static_assert(int(HEALTH_OK) == int(D::OK) && int(HEALTH_WARN) == int(D::WARN) &&
			      int(HEALTH_ERROR) == int(D::ERROR),
		      "health levels are diagnostic_msgs' levels");
	st.summary(static_cast<unsigned char>(h.level), h.message);
	for (int k = 0; k < h.n; k++)
		st.add(h.values[k].key, h.values[k].value);
}
} // namespace

void Bench::diag_loop(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	struct rec_stats rs;
	const struct health_input in = health_input_of(&rs);
	health_loop(&in, &health_);
	copy_health(health_, st);
}

void Bench::diag_backend(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	const struct health_input in = health_input_of(nullptr);
	health_backend(&in, &health_);
	copy_health(health_, st);
}

void Bench::diag_coils(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	const struct health_input in = health_input_of(nullptr);
	health_coils(&in, &health_);
	copy_health(health_, st);
}

void Bench::diag_sensors(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	const struct health_input in = health_input_of(nullptr);
	health_sensors(&in, &health_);
	copy_health(health_, st);
}

void Bench::diag_controller(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	const struct health_input in = health_input_of(nullptr);
	health_controller(&in, &health_);
	copy_health(health_, st);
}

// The bench's service names: ERROR for a while after one was found taken by another
// node (check_service_owners), with which and by whom; it was registered again.
void Bench::diag_names(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	using diagnostic_msgs::DiagnosticStatus;
	st.add("services taken and registered again", names_taken_count_);
	const bool recent = names_taken_count_ > 0 &&
			    (ros::WallTime::now() - names_taken_at_).toSec() < kNamesErrorHoldS;
	if (recent)
		st.summary(DiagnosticStatus::ERROR, "another node registered the bench's service " +
							    names_taken_ + "; registered again");
	else
		st.summary(DiagnosticStatus::OK, "every service of the bench is its own");
}

} // namespace maglev
