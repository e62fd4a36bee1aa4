#include "throwmap/model_loader.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <assimp/Importer.hpp>
#include <nlohmann/json.hpp>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "throwmap/error.hpp"
#include "throwmap/model_reroot.hpp"

namespace throwmap {

namespace fs = std::filesystem;

fs::path default_assets_dir() {
  if (const char* env = std::getenv("THROWMAP_ASSETS")) return env;
  return THROWMAP_ASSETS_DIR;
}

fs::path hubo_urdf_path() { return default_assets_dir() / "hubo_khr4" / "hubo_khr4.urdf"; }

namespace {

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError("file '" + p.string() + "'", "cannot be opened (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Parses "a b c" into exactly n finite doubles.
bool parse_numbers(const char* text, int n, std::vector<double>* out) {
  std::istringstream ss(text);
  std::vector<double> v;
  std::string tok;
  while (ss >> tok) {
    char* end = nullptr;
    const double d = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0' || !std::isfinite(d)) return false;
    v.push_back(d);
  }
  if (static_cast<int>(v.size()) != n) return false;
  if (out) *out = v;
  return true;
}

struct Context {
  fs::path base_dir;
  const ModelLoadOptions* options;
  std::map<std::string, std::shared_ptr<const MeshData>> mesh_cache;
};

fs::path resolve_mesh_path(const std::string& filename, const Context& ctx, const std::string& where) {
  const std::string pkg = "package://";
  const std::string file = "file://";
  if (filename.rfind(pkg, 0) == 0) {
    const std::string rest = filename.substr(pkg.size());
    const auto slash = rest.find('/');
    if (slash == std::string::npos) throw InputError(where, "malformed package URI '" + filename + "'");
    const std::string name = rest.substr(0, slash);
    const std::string rel = rest.substr(slash + 1);
    if (auto it = ctx.options->package_dirs.find(name); it != ctx.options->package_dirs.end())
      return it->second / rel;
    // Walk up from the URDF: a directory named after the package, or one whose
    // package.xml declares it, is the package root.
    for (fs::path dir = fs::absolute(ctx.base_dir); !dir.empty(); dir = dir.parent_path()) {
      if (dir.filename() == name) return dir / rel;
      if (fs::exists(dir / name / rel)) return dir / name / rel;
      if (fs::exists(dir / "package.xml")) {
        const std::string xml = read_file(dir / "package.xml");
        if (xml.find("<name>" + name + "</name>") != std::string::npos) return dir / rel;
      }
      if (dir == dir.parent_path()) break;
    }
    throw InputError(where, "package '" + name + "' of '" + filename + "' not found above " + ctx.base_dir.string());
  }
  if (filename.rfind(file, 0) == 0) return filename.substr(file.size());
  const fs::path p(filename);
  return p.is_absolute() ? p : ctx.base_dir / p;
}

std::shared_ptr<const MeshData> load_mesh(const fs::path& path, const Eigen::Vector3d& scale, Context& ctx,
                                          const std::string& where) {
  std::ostringstream key;
  key << path.string() << '|' << scale.x() << ' ' << scale.y() << ' ' << scale.z();
  if (auto it = ctx.mesh_cache.find(key.str()); it != ctx.mesh_cache.end()) return it->second;
  if (!fs::exists(path)) throw InputError(where, "mesh file '" + path.string() + "' does not exist");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      path.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices |
                         aiProcess_FindDegenerates | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode || scene->mNumMeshes == 0)
    throw InputError(where, "mesh file '" + path.string() + "' cannot be read: " + importer.GetErrorString());
  auto mesh = std::make_shared<MeshData>();
  mesh->path = fs::absolute(path).lexically_normal().string();
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    const int offset = static_cast<int>(mesh->vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& a = am->mVertices[v];
      const Eigen::Vector3f p(static_cast<float>(a.x * scale.x()), static_cast<float>(a.y * scale.y()),
                              static_cast<float>(a.z * scale.z()));
      if (!p.allFinite()) throw InputError(where, "mesh file '" + path.string() + "' has a non-finite vertex");
      mesh->vertices.push_back(p);
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left after SortByPType
      mesh->triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]),
                                   offset + static_cast<int>(face.mIndices[1]),
                                   offset + static_cast<int>(face.mIndices[2]));
    }
  }
  if (mesh->triangles.empty()) throw InputError(where, "mesh file '" + path.string() + "' has no triangles");
  ctx.mesh_cache[key.str()] = mesh;
  return mesh;
}

Iso3 to_iso(const urdf::Pose& pose) {
  Iso3 X = Iso3::Identity();
  X.translation() = Vec3(pose.position.x, pose.position.y, pose.position.z);
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return X;
}

// urdfdom accepts some broken input silently (NaN origins, unknown geometry): a first
// pass over the XML names the element before urdfdom sees it.
void prevalidate(const std::string& xml, const std::string& file, const ModelLoadOptions& options) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    throw InputError("file '" + file + "'",
                     std::string("not well-formed XML (line ") + std::to_string(doc.ErrorRow()) + "): " + doc.ErrorDesc());
  }
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw InputError("file '" + file + "'", "no <robot> element");

  auto check_origin = [](const TiXmlElement* parent, const std::string& where) {
    const TiXmlElement* origin = parent->FirstChildElement("origin");
    if (!origin) return;
    for (const char* attr : {"xyz", "rpy"}) {
      const char* v = origin->Attribute(attr);
      if (v && !parse_numbers(v, 3, nullptr))
        throw InputError(where + " origin " + attr, std::string("'") + v + "' is not three finite numbers");
    }
  };
  auto check_positive = [](const TiXmlElement* e, const char* attr, int n, const std::string& where) {
    const char* v = e->Attribute(attr);
    std::vector<double> nums;
    if (!v || !parse_numbers(v, n, &nums))
      throw InputError(where + " " + attr, std::string("'") + (v ? v : "") + "' is not " + std::to_string(n) +
                                               " finite number(s)");
    for (double d : nums)
      if (d <= 0) throw InputError(where + " " + attr, "sizes must be positive");
  };

  static const std::set<std::string> kJointTypes = {"revolute", "continuous", "prismatic", "fixed"};
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const char* name = j->Attribute("name");
    const std::string where = std::string("joint '") + (name ? name : "?") + "'";
    if (!name) throw InputError("joint", "a <joint> has no name");
    const char* type = j->Attribute("type");
    if (!type) throw InputError(where, "has no type");
    if (!kJointTypes.count(type)) {
      const std::string t = type;
      if (t == "floating" && options.floating_base == FloatingBase::kFix) continue;  // fixed in add_joint
      if (t == "floating")
        throw InputError(where, "type 'floating' is refused (--floating-base refuse); the default fixes the base at "
                                "the joint's origin");
      if (t == "planar") throw InputError(where, "type 'planar' is not supported (fixed-base robots only)");
      throw InputError(where, "unknown joint type '" + t + "' (revolute, continuous, prismatic or fixed)");
    }
    check_origin(j, where);
    if (const TiXmlElement* axis = j->FirstChildElement("axis")) {
      std::vector<double> a;
      const char* v = axis->Attribute("xyz");
      if (!v || !parse_numbers(v, 3, &a) || std::hypot(a[0], a[1], a[2]) < 1e-12)
        throw InputError(where + " axis", std::string("'") + (v ? v : "") + "' is not a non-zero finite vector");
    }
    if (const TiXmlElement* lim = j->FirstChildElement("limit")) {
      for (const char* attr : {"lower", "upper", "velocity", "effort"}) {
        const char* v = lim->Attribute(attr);
        if (v && !parse_numbers(v, 1, nullptr))
          throw InputError(where + " limit " + attr, std::string("'") + v + "' is not a finite number");
      }
    }
  }
  for (const TiXmlElement* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    const char* name = l->Attribute("name");
    if (!name) throw InputError("link", "a <link> has no name");
    const std::string lname = std::string("link '") + name + "'";
    if (const TiXmlElement* in = l->FirstChildElement("inertial")) {
      check_origin(in, lname + " inertial");
      if (const TiXmlElement* m = in->FirstChildElement("mass")) {
        const char* v = m->Attribute("value");
        std::vector<double> mv;
        if (!v || !parse_numbers(v, 1, &mv) || mv[0] < 0)
          throw InputError(lname + " inertial mass", "must be a finite number >= 0");
      }
      if (const TiXmlElement* I = in->FirstChildElement("inertia")) {
        for (const char* attr : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}) {
          const char* v = I->Attribute(attr);
          if (v && !parse_numbers(v, 1, nullptr))
            throw InputError(lname + " inertia " + attr, std::string("'") + v + "' is not a finite number");
        }
      }
    }
    for (const char* kind : {"visual", "collision"}) {
      int index = 0;
      for (const TiXmlElement* g = l->FirstChildElement(kind); g; g = g->NextSiblingElement(kind), ++index) {
        const std::string where = lname + " " + kind + " #" + std::to_string(index);
        check_origin(g, where);
        const TiXmlElement* geom = g->FirstChildElement("geometry");
        if (!geom || !geom->FirstChildElement())
          throw InputError(where, "has no <geometry>");
        const TiXmlElement* shape = geom->FirstChildElement();
        const std::string sv = shape->Value();
        if (sv == "box") check_positive(shape, "size", 3, where + " box");
        else if (sv == "cylinder") {
          check_positive(shape, "radius", 1, where + " cylinder");
          check_positive(shape, "length", 1, where + " cylinder");
        } else if (sv == "sphere") check_positive(shape, "radius", 1, where + " sphere");
        else if (sv == "mesh") {
          if (!shape->Attribute("filename")) throw InputError(where + " mesh", "has no filename");
          if (const char* sc = shape->Attribute("scale"))
            if (!parse_numbers(sc, 3, nullptr)) throw InputError(where + " mesh scale", "is not three finite numbers");
        } else {
          throw InputError(where, "unsupported geometry <" + sv + "> (box, cylinder, sphere or mesh)");
        }
      }
    }
  }
}

Shape to_shape(const urdf::Geometry& g, const urdf::Pose& origin, Context& ctx, const std::string& where,
               bool load_meshes) {
  Shape s;
  s.X_LG = to_iso(origin);
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(g);
      s.type = ShapeType::kBox;
      s.half_extents = 0.5 * Vec3(b.dim.x, b.dim.y, b.dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      s.type = ShapeType::kCylinder;
      s.radius = c.radius;
      s.length = c.length;
      break;
    }
    case urdf::Geometry::SPHERE: {
      s.type = ShapeType::kSphere;
      s.radius = static_cast<const urdf::Sphere&>(g).radius;
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(g);
      s.type = ShapeType::kMesh;
      const fs::path path = resolve_mesh_path(m.filename, ctx, where);
      if (load_meshes) {
        s.mesh = load_mesh(path, Vec3(m.scale.x, m.scale.y, m.scale.z), ctx, where);
      } else if (!fs::exists(path)) {
        throw InputError(where, "mesh file '" + path.string() + "' does not exist");
      }
      break;
    }
  }
  return s;
}

// Appends the link; its parent joint (if any) is already in the model.
int add_link(const urdf::Link& ul, int parent_joint, Context& ctx, Model& model) {
  Link link;
  link.name = ul.name;
  link.parent_joint = parent_joint;
  const int link_index = static_cast<int>(model.links.size());
  if (parent_joint >= 0) {
    Joint& joint = model.joints[static_cast<std::size_t>(parent_joint)];
    link.parent_link = joint.parent_link;
    joint.child_link = link_index;
    model.links[static_cast<std::size_t>(joint.parent_link)].child_joints.push_back(parent_joint);
  }
  const std::string lname = "link '" + ul.name + "'";
  if (ul.inertial) {
    const auto& in = *ul.inertial;
    link.inertial.mass = in.mass;
    const Iso3 X_LI = to_iso(in.origin);
    link.inertial.p_LCom = X_LI.translation();
    Mat3 I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    // I about the COM re-expressed in link axes: R I R^T.
    link.inertial.I_Com = X_LI.linear() * I * X_LI.linear().transpose();
  }
  for (std::size_t i = 0; i < ul.visual_array.size(); ++i) {
    const auto& v = ul.visual_array[i];
    if (v && v->geometry)
      link.visuals.push_back(to_shape(*v->geometry, v->origin, ctx, lname + " visual #" + std::to_string(i),
                                      ctx.options->load_visual_meshes));
  }
  for (std::size_t i = 0; i < ul.collision_array.size(); ++i) {
    const auto& c = ul.collision_array[i];
    if (c && c->geometry)
      link.collisions.push_back(to_shape(*c->geometry, c->origin, ctx, lname + " collision #" + std::to_string(i),
                                         ctx.options->load_collision_meshes));
  }
  model.links.push_back(std::move(link));
  return link_index;
}

// Appends the joint (child link filled in by add_link) and gives movable ones a q index.
int add_joint(const urdf::Joint& uj, int parent_link, const ModelLoadOptions& options, Model& model) {
  Joint j;
  j.name = uj.name;
  j.parent_link = parent_link;
  j.X_PJ = to_iso(uj.parent_to_joint_origin_transform);
  const std::string jname = "joint '" + uj.name + "'";
  switch (uj.type) {
    case urdf::Joint::REVOLUTE: j.type = JointType::kRevolute; break;
    case urdf::Joint::CONTINUOUS: j.type = JointType::kContinuous; break;
    case urdf::Joint::PRISMATIC: j.type = JointType::kPrismatic; break;
    case urdf::Joint::FIXED: j.type = JointType::kFixed; break;
    case urdf::Joint::FLOATING:
      // A floating base held where the URDF puts it: the robot stands fixed at its rest pose.
      if (options.floating_base != FloatingBase::kFix) throw InputError(jname, "type 'floating' is refused");
      j.type = JointType::kFixed;
      model.fixed_floating_joints.push_back(uj.name);
      break;
    default: throw InputError(jname, "joint type not supported (fixed-base robots only)");
  }
  if (j.movable()) {
    j.axis = Vec3(uj.axis.x, uj.axis.y, uj.axis.z).normalized();
    if (j.type == JointType::kContinuous) {
      j.lower = -std::numeric_limits<double>::infinity();
      j.upper = std::numeric_limits<double>::infinity();
    } else {
      if (!uj.limits) throw InputError(jname, "a " + std::string(to_string(j.type)) + " joint needs <limit>");
      j.lower = uj.limits->lower;
      j.upper = uj.limits->upper;
      if (!(j.lower <= j.upper)) throw InputError(jname + " limit", "lower must not exceed upper");
    }
    if (uj.limits) {
      j.max_velocity = uj.limits->velocity;
      j.max_effort = uj.limits->effort;
    }
    j.q_index = model.nq();
    model.q_joints.push_back(static_cast<int>(model.joints.size()));
  }
  model.joints.push_back(j);
  return static_cast<int>(model.joints.size()) - 1;
}

Model build(const urdf::ModelInterface& u, Context& ctx, const std::string& source) {
  Model model;
  model.name = u.getName();
  model.source_path = source;
  const urdf::LinkConstSharedPtr root = u.getRoot();
  if (!root) throw InputError("file '" + source + "'", "no root link");

  // Depth-first from the root (as Pinocchio orders joints): a topological order in
  // which every serial chain is contiguous in q. Siblings in urdfdom's (name) order.
  add_link(*root, -1, ctx, model);
  std::vector<std::pair<urdf::JointConstSharedPtr, int>> stack;  // (joint, parent link index)
  auto push_children = [&stack](const urdf::Link& ul, int link_index) {
    for (auto it = ul.child_joints.rbegin(); it != ul.child_joints.rend(); ++it) stack.emplace_back(*it, link_index);
  };
  push_children(*root, 0);
  while (!stack.empty()) {
    auto [uj, parent_link] = stack.back();
    stack.pop_back();
    const urdf::LinkConstSharedPtr child = u.getLink(uj->child_link_name);
    if (!child) throw InputError("joint '" + uj->name + "'", "child link '" + uj->child_link_name + "' does not exist");
    const int joint_index = add_joint(*uj, parent_link, *ctx.options, model);
    const int link_index = add_link(*child, joint_index, ctx, model);
    push_children(*child, link_index);
  }
  if (model.links.size() != u.links_.size())
    throw InputError("file '" + source + "'", "links not connected to the root '" + root->name + "'");
  return model;
}

// poses.json: {"poses": {"home": {"joints": {"RSR": -0.05, ...}, "why": "..."}}};
// unlisted joints are 0. Every value must name a movable joint and lie within its limits.
void load_named_poses(const fs::path& file, Model& model) {
  const std::string where = "file '" + file.string() + "'";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file(file));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where, std::string("not valid JSON: ") + e.what());
  }
  if (!j.contains("poses") || !j["poses"].is_object()) throw InputError(where, "needs an object 'poses'");
  for (const auto& [name, pose] : j["poses"].items()) {
    const std::string pwhere = where + " pose '" + name + "'";
    if (!pose.is_object() || !pose.contains("joints") || !pose["joints"].is_object())
      throw InputError(pwhere, "needs an object 'joints'");
    VecX q = model.zero_configuration();
    for (const auto& [joint, value] : pose["joints"].items()) {
      const auto qi = model.find_q(joint);
      if (!qi) throw InputError(pwhere, "unknown or fixed joint '" + joint + "'");
      if (!value.is_number()) throw InputError(pwhere + " joint '" + joint + "'", "must be a number");
      q[*qi] = value.get<double>();
    }
    if (!model.within_limits(q)) throw InputError(pwhere, "outside the joint limits");
    model.named_poses[name] = q;
  }
}

Model load_from_xml(const std::string& xml, const fs::path& base_dir, const std::string& source,
                    const ModelLoadOptions& options) {
  prevalidate(xml, source, options);
  const urdf::ModelInterfaceSharedPtr u = urdf::parseURDF(xml);
  if (!u)
    throw InputError("file '" + source + "'",
                     "rejected by the URDF parser (missing parent/child link, duplicate names or a loop)");
  Context ctx{base_dir, &options, {}};
  return build(*u, ctx, source);
}

}  // namespace

Model load_model_from_string(const std::string& urdf_xml, const fs::path& base_dir, const ModelLoadOptions& options) {
  Model model = load_from_xml(urdf_xml, base_dir, "<string>", options);
  apply_proxy_source(model, options.proxies, options.proxy_threads, {}, options.proxy_cache_dir);
  if (!options.root_link.empty()) return reroot(model, options.root_link);
  return model;
}

Model load_model(const fs::path& urdf_path, const ModelLoadOptions& options) {
  const fs::path base = urdf_path.has_parent_path() ? urdf_path.parent_path() : fs::path(".");
  Model model = load_from_xml(read_file(urdf_path), base, fs::absolute(urdf_path).lexically_normal().string(), options);
  if (const fs::path poses = base / "poses.json"; fs::exists(poses)) load_named_poses(poses, model);
  apply_proxy_source(model, options.proxies, options.proxy_threads, {}, options.proxy_cache_dir);
  if (!options.root_link.empty()) return reroot(model, options.root_link);
  return model;
}

}  // namespace throwmap
