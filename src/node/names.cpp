// names.cpp - the bench's service names kept its own: found taken on the master's map,
// registered again, and reported on /diagnostics (health.h decides). Issue 13's.
#include "node.h"

#include "convert.h"

namespace maglev {

// The bench's own service names, as the master maps them (getSystemState's third list):
// a service another node registered under one of them takes it from the bench (the master
// keeps the latest registration), and when that node leaves, the name is gone. Each one
// taken is reported (an ERROR on /diagnostics, for HEALTH_NAMES_HOLD_S) and registered
// again (when: health_names_should_retake()), which maps it back to the bench; the other
// node's unregistration then no longer matches and changes nothing.
void Bench::check_service_owners(XmlRpc::XmlRpcValue &payload)
{
	if (payload.getType() != XmlRpc::XmlRpcValue::TypeArray || payload.size() < 3)
		return;
	const std::string me = ros::this_node::getName();
	const double now_s = ros::WallTime::now().toSec();
	struct health_names_round round = {};
	for (int id = 0; id < SRV_COUNT; id++) {
		const std::string name = srv_[id].getService();
		if (name.empty())
			continue;
		std::string owner;
		for (int i = 0; i < payload[2].size(); i++) {
			if (std::string(payload[2][i][0]) != name)
				continue;
			for (int j = 0; j < payload[2][i][1].size(); j++)
				owner = std::string(payload[2][i][1][j]);
		}
		char log[HEALTH_MESSAGE_MAX + 64];
		if (health_names_seen(&names_, &round, id, name.c_str(), owner.c_str(), me.c_str(),
				      now_s, log, sizeof(log))) {
			ROS_ERROR("maglev bench: %s", log);
			srv_[id].shutdown();
			srv_[id] = advertise_service(id);
		}
	}
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // the diagnostics read it
	health_names_commit(&names_, &round, now_s);
}

// The bench's service names: ERROR for a while after one was found taken by another
// node (check_service_owners), with which and by whom; it was registered again.
void Bench::diag_names(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	health_names_status(&names_, ros::WallTime::now().toSec(), &health_);
	to_diagnostic(health_, st);
}

} // namespace maglev
