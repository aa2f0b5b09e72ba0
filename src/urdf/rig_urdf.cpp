// rig_urdf.cpp - URDF (urdfdom) to rig frames; see include/maglev/rig_urdf.h.
#include "maglev/rig_urdf.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

namespace {

int fail(char *err, size_t errlen, const std::string &msg)
{
	if (err && errlen)
		std::snprintf(err, errlen, "URDF: %s", msg.c_str());
	return MAGLEV_EINVAL;
}

// Rigid transform: p_parent = R * p_child + t.
struct Xform {
	double R[3][3];
	double t[3];
};

Xform identity()
{
	Xform x{};
	for (int i = 0; i < 3; i++)
		x.R[i][i] = 1.0;
	return x;
}

Xform from_pose(const urdf::Pose &p)
{
	Xform x{};
	double qx = p.rotation.x, qy = p.rotation.y, qz = p.rotation.z, qw = p.rotation.w;
	double n = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
	if (n > 0) {
		qx /= n;
		qy /= n;
		qz /= n;
		qw /= n;
	}
	x.R[0][0] = 1 - 2 * (qy * qy + qz * qz);
	x.R[0][1] = 2 * (qx * qy - qz * qw);
	x.R[0][2] = 2 * (qx * qz + qy * qw);
	x.R[1][0] = 2 * (qx * qy + qz * qw);
	x.R[1][1] = 1 - 2 * (qx * qx + qz * qz);
	x.R[1][2] = 2 * (qy * qz - qx * qw);
	x.R[2][0] = 2 * (qx * qz - qy * qw);
	x.R[2][1] = 2 * (qy * qz + qx * qw);
	x.R[2][2] = 1 - 2 * (qx * qx + qy * qy);
	x.t[0] = p.position.x;
	x.t[1] = p.position.y;
	x.t[2] = p.position.z;
	return x;
}

// a * b: first b, then a.
Xform compose(const Xform &a, const Xform &b)
{
	Xform x{};
	for (int i = 0; i < 3; i++) {
		for (int j = 0; j < 3; j++)
			for (int k = 0; k < 3; k++)
				x.R[i][j] += a.R[i][k] * b.R[k][j];
		x.t[i] = a.t[i];
		for (int k = 0; k < 3; k++)
			x.t[i] += a.R[i][k] * b.t[k];
	}
	return x;
}

bool finite_pose(const urdf::Pose &p)
{
	return std::isfinite(p.position.x) && std::isfinite(p.position.y) &&
	       std::isfinite(p.position.z) && std::isfinite(p.rotation.x) &&
	       std::isfinite(p.rotation.y) && std::isfinite(p.rotation.z) &&
	       std::isfinite(p.rotation.w);
}

} // namespace

extern "C" int rig_urdf_parse(const char *xml, struct rig_frame *frames, int max_frames,
			      int *n_frames, struct rig_body *body, char *err, size_t errlen)
{
	return rig_urdf_parse_prefixed(xml, "", frames, max_frames, n_frames, body, err, errlen);
}

extern "C" int rig_urdf_parse_prefixed(const char *xml, const char *prefix_c,
				       struct rig_frame *frames, int max_frames, int *n_frames,
				       struct rig_body *body, char *err, size_t errlen)
{
	const std::string prefix = prefix_c ? prefix_c : "";
	const std::string base_name = prefix + "maglev_base", plat_name = prefix + "maglev_platform";
	*n_frames = 0;
	if (!xml)
		return fail(err, errlen, "no robot description");
	// urdfdom before 5.1 (Debian 12 has 3.0) passes parts of the text, names and values it
	// cannot parse, to console_bridge as a printf format (ros/urdfdom#243): a '%n' in a
	// material's name wrote through a stray pointer (found by test/fuzz/fuzz_urdf.cpp).
	// Nothing of this package's URDF needs a '%'; a description with one is refused, and
	// so is one with a numeric character reference (TinyXML turns "&#37;" into a '%').
	const char *pct = std::strchr(xml, '%'), *ref = std::strstr(xml, "&#");
	if (pct || ref) {
		const char *at = pct && (!ref || pct < ref) ? pct : ref;
		int line = 1;
		for (const char *c = xml; c < at; c++)
			line += *c == '\n';
		return fail(err, errlen,
			    std::string(at == pct ? "the description has a '%'"
						  : "the description has a numeric character "
						    "reference ('&#')") +
				    " (line " + std::to_string(line) +
				    "), which urdfdom 3.0 could take as a printf format "
				    "(ros/urdfdom#243); refused");
	}
	urdf::ModelInterfaceSharedPtr model;
	// TinyXML 2.6.2 (under urdfdom) steps over a UTF-8 lead byte's whole length in a name,
	// past the terminating NUL when the text ends inside one, and reads beyond the buffer
	// (found by test/fuzz/fuzz_urdf.cpp). NULs after the text keep those reads inside it.
	std::string text(xml);
	text.append(16, '\0');
	try {
		model = urdf::parseURDF(text);
	} catch (const std::exception &e) {
		return fail(err, errlen, std::string("parse error: ") + e.what());
	}
	if (!model)
		return fail(err, errlen, "not a valid URDF (urdfdom could not parse it)");
	urdf::LinkConstSharedPtr base = model->getLink(base_name);
	urdf::LinkConstSharedPtr plat = model->getLink(plat_name);
	if (!base)
		return fail(err, errlen, "no link " + base_name);
	if (!plat)
		return fail(err, errlen, "no link " + plat_name);
	urdf::JointConstSharedPtr pj = plat->parent_joint;
	if (!pj || pj->type != urdf::Joint::FLOATING || pj->parent_link_name != base_name)
		return fail(err, errlen,
			    "maglev_platform must hang from maglev_base by a floating joint");
	if (!finite_pose(pj->parent_to_joint_origin_transform))
		return fail(err, errlen, "platform joint origin is not finite");
	{
		const urdf::Pose &o = pj->parent_to_joint_origin_transform;
		if (std::fabs(o.position.x) + std::fabs(o.position.y) + std::fabs(o.position.z) >
			    1e-12 ||
		    std::fabs(std::fabs(o.rotation.w) - 1.0) > 1e-12)
			return fail(err, errlen,
				    "the floating joint's origin must be the identity: maglev_base's "
				    "origin is the platform's nominal pose");
	}
	if (!plat->inertial)
		return fail(err, errlen, "maglev_platform has no <inertial>");
	{
		const urdf::Inertial &in = *plat->inertial;
		if (!finite_pose(in.origin))
			return fail(err, errlen, "maglev_platform inertial origin is not finite");
		Xform io = from_pose(in.origin);
		double I[3][3] = {{in.ixx, in.ixy, in.ixz}, {in.ixy, in.iyy, in.iyz},
				  {in.ixz, in.iyz, in.izz}};
		body->mass_kg = in.mass;
		for (int i = 0; i < 3; i++)
			body->com_m[i] = io.t[i];
		// inertia in platform axes: R I R^T
		for (int i = 0; i < 3; i++)
			for (int j = 0; j < 3; j++) {
				double s = 0;
				for (int k = 0; k < 3; k++)
					for (int l = 0; l < 3; l++)
						s += io.R[i][k] * I[k][l] * io.R[j][l];
				body->inertia_kg_m2[i][j] = s;
			}
	}

	std::vector<urdf::LinkSharedPtr> links;
	model->getLinks(links);
	int n = 0;
	for (const auto &link : links) {
		if (link->name == base_name || link->name == plat_name)
			continue;
		// every link carries the prefix; the rig knows it without
		if (link->name.compare(0, prefix.size(), prefix) != 0)
			return fail(err, errlen, "link " + link->name + " lacks the frame prefix '" +
							 prefix + "'");
		const std::string bare = link->name.substr(prefix.size());
		// walk up through fixed joints to one of the two bodies
		Xform x = identity();
		urdf::LinkConstSharedPtr l = link;
		enum rig_parent parent = RIG_ON_BASE;
		bool ok = false;
		while (l && l->parent_joint) {
			urdf::JointConstSharedPtr j = l->parent_joint;
			if (j->type != urdf::Joint::FIXED)
				return fail(err, errlen, "link " + link->name +
								 " is attached through a moving joint " +
								 j->name);
			if (!finite_pose(j->parent_to_joint_origin_transform))
				return fail(err, errlen, "joint " + j->name + ": origin is not finite");
			x = compose(from_pose(j->parent_to_joint_origin_transform), x);
			if (j->parent_link_name == base_name) {
				parent = RIG_ON_BASE;
				ok = true;
				break;
			}
			if (j->parent_link_name == plat_name) {
				parent = RIG_ON_PLATFORM;
				ok = true;
				break;
			}
			l = model->getLink(j->parent_link_name);
		}
		if (!ok)
			return fail(err, errlen, "link " + link->name +
							 " is attached to neither maglev_base nor "
							 "maglev_platform");
		if (n >= max_frames)
			return fail(err, errlen, "too many links");
		if (bare.size() >= MAGLEV_NAME_LEN)
			return fail(err, errlen, "link name too long: " + link->name);
		struct rig_frame *f = &frames[n++];
		std::snprintf(f->name, sizeof(f->name), "%s", bare.c_str());
		f->parent = parent;
		for (int i = 0; i < 3; i++) {
			f->pos_m[i] = x.t[i];
			for (int k = 0; k < 3; k++)
				f->R[i][k] = x.R[i][k];
		}
	}
	*n_frames = n;
	return 0;
}

extern "C" int rig_urdf_parse_file(const char *path, struct rig_frame *frames, int max_frames,
				   int *n_frames, struct rig_body *body, char *err,
				   size_t errlen)
{
	std::ifstream in(path);
	if (!in) {
		*n_frames = 0;
		return fail(err, errlen, std::string("cannot open ") + path);
	}
	std::stringstream ss;
	ss << in.rdbuf();
	return rig_urdf_parse(ss.str().c_str(), frames, max_frames, n_frames, body, err, errlen);
}
