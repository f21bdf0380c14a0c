//! URDF loader: turns a URDF (via `urdf-rs`) into a kinematic tree of moving
//! joints with one chain per end effector, as Pinocchio's `buildModelFromUrdf`
//! followed by `buildReducedModel` reads it.
//!
//! For every end-effector link the loader walks the tree from the root to that
//! link; the moving joints met (revolute, continuous, prismatic) become bodies,
//! each after its parent, a joint shared by two chains once. Every other joint
//! is rigid: fixed joints, and locked joints held at a position (see
//! [`JointLock`]): a moving joint on no chain (a finger, a head, a wheel) is
//! locked at 0 clamped into its limits; a joint the caller names is locked at
//! the caller's value (or that default); a `<mimic>` joint is locked at
//! `multiplier * leader + offset` of its leader's locked value (a mimic joint
//! whose leader moves is refused: followers are not modelled). Floating,
//! planar and spherical joints are held at their origin, only when named.
//!
//! A rigid joint's transform folds into the next moving joint's origin (or
//! into the chain's tip transform), and the inertial of every link welded to a
//! moving body by rigid joints is merged into that body (mass, centre of mass,
//! and inertia by the parallel-axis theorem). Links welded to the root do not
//! move and drop out of the dynamics.
//!
//! A link with zero mass and zero inertia is a frame (a tool frame, a sensor
//! mount). Links welded to the root do not move: their inertials are only
//! checked for finite numbers. A moving link's inertia whose principal moments are below zero, or break the
//! triangle inequality, by at most [`INERTIA_TOLERANCE`] of the largest moment
//! is accepted as written (CAD rounding) and noted in
//! [`Robot::inertia_notes`]. Tags the dynamics do not need (`<visual>`,
//! `<collision>`, meshes, `<gazebo>`, `<transmission>`, ...) are ignored, and
//! no `package://` path is resolved.
//!
//! Anything the model cannot represent is an error naming the link or joint:
//! an unnamed floating or planar joint, kinematic loops, a missing parent or
//! child link, several roots, negative mass, mass zero with an inertia, an
//! inertia outside the physical set by more than the tolerance, a moving joint
//! that moves no mass, an axis of zero length, inconsistent limits, a lock
//! naming an unknown or a fixed joint or a value outside the limits.

use std::collections::HashMap;

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::actuator::Actuator;
use crate::error::ModelError;
use crate::friction::Friction;
use crate::model::{Body, Chain, InertiaNote, JointKind, LockReason, LockedJoint, Robot, GRAVITY};
use crate::spatial::{axis_angle, Transform};

/// Default Stribeck velocity (rad/s) for friction read from a URDF, whose
/// `<dynamics>` element has no such parameter.
pub const DEFAULT_STRIBECK_VELOCITY: f64 = 0.01;

/// Relative tolerance on a link inertia's principal moments: a moment below
/// zero, or above the sum of the other two, by at most this fraction of the
/// largest moment is CAD rounding and accepted.
pub const INERTIA_TOLERANCE: f64 = 1e-6;

/// Axes shorter than this are treated as zero.
const MIN_AXIS_NORM: f64 = 1e-9;

/// A joint the caller asks to hold fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLock<'a> {
    /// The joint's URDF name.
    pub joint: &'a str,
    /// The position to hold it at (rad or m); `None`: 0 clamped into its
    /// limits. Floating, planar and spherical joints take no value: they are
    /// held at their origin.
    pub value: Option<f64>,
}

/// What to build from a URDF.
#[derive(Debug, Clone, Copy, Default)]
pub struct UrdfOptions<'a> {
    /// End-effector links, one chain each, in this order; empty: every leaf
    /// link (a link that is no joint's parent), in document order.
    pub end_effectors: &'a [&'a str],
    /// Joints to hold fixed besides those on no chain.
    pub locked: &'a [JointLock<'a>],
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Fixed,
    Moving(JointKind),
    /// Floating, planar, spherical: several degrees of freedom.
    MultiDof,
}

struct Inertial {
    mass: f64,
    /// Centre of mass in the link frame.
    com: Vector3<f64>,
    /// Inertia about the centre of mass, link-frame axes.
    inertia: Matrix3<f64>,
}

impl Robot {
    /// Builds a model from URDF text with one chain per named end-effector
    /// link, in that order (none: every leaf link), and every joint on no
    /// chain locked.
    pub fn from_urdf_str(urdf: &str, end_effectors: &[&str]) -> Result<Robot, ModelError> {
        Robot::from_urdf_with(
            urdf,
            &UrdfOptions {
                end_effectors,
                locked: &[],
            },
        )
    }

    /// Builds a model from URDF text with one chain per leaf link (links that
    /// are no joint's parent), in document order.
    pub fn from_urdf_str_auto(urdf: &str) -> Result<Robot, ModelError> {
        Robot::from_urdf_with(urdf, &UrdfOptions::default())
    }

    /// Builds a model from URDF text with the given end effectors and locked
    /// joints.
    pub fn from_urdf_with(urdf: &str, options: &UrdfOptions) -> Result<Robot, ModelError> {
        build(&parse(urdf)?, options)
    }

    /// Reads a URDF file; see [`Robot::from_urdf_str`]. An empty
    /// `end_effectors` means "every leaf link".
    pub fn from_urdf_file(
        path: &std::path::Path,
        end_effectors: &[&str],
    ) -> Result<Robot, ModelError> {
        Robot::from_urdf_file_with(
            path,
            &UrdfOptions {
                end_effectors,
                locked: &[],
            },
        )
    }

    /// Reads a URDF file; see [`Robot::from_urdf_with`].
    pub fn from_urdf_file_with(
        path: &std::path::Path,
        options: &UrdfOptions,
    ) -> Result<Robot, ModelError> {
        Robot::from_urdf_with(&read_urdf_file(path)?, options)
    }
}

/// Parses URDF text within the bounds of [`crate::xml_limits`].
pub(crate) fn parse(urdf: &str) -> Result<urdf_rs::Robot, ModelError> {
    crate::xml_limits::check(urdf)?;
    urdf_rs::read_from_string(urdf).map_err(|e| ModelError::UrdfParse(e.to_string()))
}

/// The root link of a URDF (the one link that is no joint's child): the
/// fixed frame of the robot's tree, e.g. `base_link` on the Scout and
/// [`crate::BASE_LINK`] on composed arms. The URDF errors of [`parse`] and of
/// the tree (several roots, a loop) are returned as the loader returns them.
pub fn root_link(urdf: &str) -> Result<String, ModelError> {
    let parsed = parse(urdf)?;
    let t = tree(&parsed)?;
    Ok(parsed.links[t.root].name.clone())
}

/// Reads a URDF file, at most one byte past [`crate::xml_limits::MAX_URDF_BYTES`]
/// (so a huge file or an endless stream is refused without reading it whole;
/// parsing then refuses the oversize text).
pub fn read_urdf_file(path: &std::path::Path) -> Result<String, ModelError> {
    use std::io::Read as _;
    let fail = |e: std::io::Error| ModelError::UrdfRead {
        path: path.display().to_string(),
        reason: e.to_string(),
    };
    let mut text = String::new();
    std::fs::File::open(path)
        .map_err(fail)?
        .take(crate::xml_limits::MAX_URDF_BYTES as u64 + 1)
        .read_to_string(&mut text)
        .map_err(fail)?;
    Ok(text)
}

fn finite3(v: &[f64; 3], name: impl FnOnce() -> String) -> Result<(), ModelError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ModelError::NonFinite { name: name() })
    }
}

fn pose(p: &urdf_rs::Pose, owner: &str) -> Result<Transform, ModelError> {
    finite3(&p.xyz.0, || format!("origin xyz of '{owner}'"))?;
    finite3(&p.rpy.0, || format!("origin rpy of '{owner}'"))?;
    Ok(Transform::from_xyz_rpy(p.xyz.0, p.rpy.0))
}

fn inertial(link: &urdf_rs::Link) -> Result<Inertial, ModelError> {
    let i = &link.inertial;
    let t = pose(&i.origin, &link.name)?;
    let m = i.mass.value;
    let n = &i.inertia;
    let values = [m, n.ixx, n.ixy, n.ixz, n.iyy, n.iyz, n.izz];
    if !values.iter().all(|x| x.is_finite()) {
        return Err(ModelError::NonFinite {
            name: format!("inertial of link '{}'", link.name),
        });
    }
    let local = Matrix3::new(
        n.ixx, n.ixy, n.ixz, n.ixy, n.iyy, n.iyz, n.ixz, n.iyz, n.izz,
    );
    // The inertial frame's rotation: I_link = R I R^T.
    let r = t.rotation;
    Ok(Inertial {
        mass: m,
        com: t.translation,
        inertia: r * local * r.transpose(),
    })
}

/// Checks that a moving link's inertial is physical: mass not negative, a
/// zero mass with a zero inertia (a frame), principal moments not below zero
/// and within the triangle inequality up to [`INERTIA_TOLERANCE`] (noted when
/// only within the tolerance).
fn check_physical(
    link: &str,
    i: &Inertial,
    notes: &mut Vec<InertiaNote>,
) -> Result<(), ModelError> {
    if i.mass < 0.0 {
        return Err(ModelError::NonPositiveMass {
            link: link.to_string(),
            mass: i.mass,
        });
    }
    if i.mass == 0.0 {
        if i.inertia.iter().any(|x| *x != 0.0) {
            return Err(ModelError::MasslessInertia {
                link: link.to_string(),
            });
        }
        return Ok(());
    }
    let mut e = SymmetricEigen::new(i.inertia).eigenvalues;
    e.as_mut_slice().sort_by(f64::total_cmp);
    let moments = [e[0], e[1], e[2]];
    let tol = INERTIA_TOLERANCE * moments[2].max(0.0);
    if moments[0].is_nan() || moments[0] < -tol {
        return Err(ModelError::InertiaNotPositiveDefinite {
            link: link.to_string(),
            min_eigenvalue: moments[0],
        });
    }
    if moments[2] > moments[0] + moments[1] + tol {
        return Err(ModelError::InertiaTriangleInequality {
            link: format!("link '{link}'"),
            moments,
        });
    }
    if moments[0] < 0.0 || moments[2] > moments[0] + moments[1] {
        notes.push(InertiaNote {
            link: link.to_string(),
            moments,
        });
    }
    Ok(())
}

/// Accumulates inertials expressed in one frame: mass, first moment, and
/// inertia about the frame origin.
#[derive(Default)]
struct MassSum {
    mass: f64,
    moment: Vector3<f64>,
    inertia_origin: Matrix3<f64>,
}

impl MassSum {
    fn add(&mut self, frame_from_link: &Transform, i: &Inertial) {
        if i.mass == 0.0 {
            return;
        }
        let c = frame_from_link.apply(&i.com);
        let r = frame_from_link.rotation;
        let ic = r * i.inertia * r.transpose();
        let cx = c.cross_matrix();
        self.mass += i.mass;
        self.moment += c * i.mass;
        self.inertia_origin += ic + cx * cx.transpose() * i.mass;
    }

    /// (mass, centre of mass, inertia about the centre of mass).
    fn finish(&self) -> (f64, Vector3<f64>, Matrix3<f64>) {
        if self.mass <= 0.0 {
            return (0.0, Vector3::zeros(), Matrix3::zeros());
        }
        let c = self.moment / self.mass;
        let cx = c.cross_matrix();
        let ic = self.inertia_origin - cx * cx.transpose() * self.mass;
        (self.mass, c, (ic + ic.transpose()) * 0.5)
    }
}

/// The joint tree of a URDF: links and joints by index.
struct Tree<'a> {
    robot: &'a urdf_rs::Robot,
    link_index: HashMap<&'a str, usize>,
    joint_index: HashMap<&'a str, usize>,
    /// parent_joint[link] = joint whose child it is.
    parent_joint: Vec<Option<usize>>,
    /// children[link] = joints below it.
    children: Vec<Vec<usize>>,
    /// parent_link[joint], child_link[joint].
    parent_link: Vec<usize>,
    child_link: Vec<usize>,
    kinds: Vec<Kind>,
    root: usize,
}

fn joint_kind(joint: &urdf_rs::Joint) -> Kind {
    match joint.joint_type {
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
            Kind::Moving(JointKind::Revolute)
        }
        urdf_rs::JointType::Prismatic => Kind::Moving(JointKind::Prismatic),
        urdf_rs::JointType::Fixed => Kind::Fixed,
        urdf_rs::JointType::Floating
        | urdf_rs::JointType::Planar
        | urdf_rs::JointType::Spherical => Kind::MultiDof,
    }
}

fn type_name(joint: &urdf_rs::Joint) -> String {
    format!("{:?}", joint.joint_type).to_lowercase()
}

fn tree(robot: &urdf_rs::Robot) -> Result<Tree<'_>, ModelError> {
    // Links and joints by name, with the duplicates refused.
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(ModelError::DuplicateName {
                what: "link",
                name: l.name.clone(),
            });
        }
    }
    let mut joint_index: HashMap<&str, usize> = HashMap::new();
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut parent_link = Vec::with_capacity(robot.joints.len());
    let mut child_link = Vec::with_capacity(robot.joints.len());
    let mut kinds = Vec::with_capacity(robot.joints.len());
    for (j, joint) in robot.joints.iter().enumerate() {
        if joint_index.insert(joint.name.as_str(), j).is_some() {
            return Err(ModelError::DuplicateName {
                what: "joint",
                name: joint.name.clone(),
            });
        }
        kinds.push(joint_kind(joint));
        let parent = *link_index.get(joint.parent.link.as_str()).ok_or_else(|| {
            ModelError::MissingParentLink {
                joint: joint.name.clone(),
                link: joint.parent.link.clone(),
            }
        })?;
        let child = *link_index.get(joint.child.link.as_str()).ok_or_else(|| {
            ModelError::MissingChildLink {
                joint: joint.name.clone(),
                link: joint.child.link.clone(),
            }
        })?;
        if let Some(other) = parent_joint[child] {
            return Err(ModelError::KinematicLoop {
                link: joint.child.link.clone(),
                detail: format!(
                    "it is the child of both '{}' and '{}'",
                    robot.joints[other].name, joint.name
                ),
            });
        }
        parent_joint[child] = Some(j);
        children[parent].push(j);
        parent_link.push(parent);
        child_link.push(child);
    }

    // Exactly one root, and every link reachable from it (else a cycle).
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    if roots.len() != 1 {
        let names: Vec<&str> = roots
            .iter()
            .map(|&l| robot.links[l].name.as_str())
            .collect();
        if roots.is_empty() && !robot.links.is_empty() {
            return Err(ModelError::KinematicLoop {
                link: robot.links[0].name.clone(),
                detail: "every link has a parent joint, so the joints form a cycle".into(),
            });
        }
        return Err(ModelError::RootCount {
            count: roots.len(),
            names: names.join(", "),
        });
    }
    let root = roots[0];
    let mut reached = vec![false; robot.links.len()];
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        reached[l] = true;
        for &j in &children[l] {
            stack.push(child_link[j]);
        }
    }
    if let Some(l) = (0..robot.links.len()).find(|&l| !reached[l]) {
        return Err(ModelError::KinematicLoop {
            link: robot.links[l].name.clone(),
            detail: "it is not reachable from the root, so its joints form a cycle".into(),
        });
    }
    Ok(Tree {
        robot,
        link_index,
        joint_index,
        parent_joint,
        children,
        parent_link,
        child_link,
        kinds,
        root,
    })
}

impl Tree<'_> {
    /// Joints from the root down to `link`, root first.
    fn path(&self, link: usize) -> Vec<usize> {
        let mut path = Vec::new();
        let mut l = link;
        while let Some(j) = self.parent_joint[l] {
            path.push(j);
            l = self.parent_link[j];
        }
        path.reverse();
        path
    }
}

/// Position limits of a one-DOF joint (`+-inf` for continuous joints).
fn limits(joint: &urdf_rs::Joint) -> Result<(f64, f64), ModelError> {
    if matches!(joint.joint_type, urdf_rs::JointType::Continuous) {
        return Ok((f64::NEG_INFINITY, f64::INFINITY));
    }
    let (lo, hi) = (joint.limit.lower, joint.limit.upper);
    if !lo.is_finite() || !hi.is_finite() {
        return Err(ModelError::NonFinite {
            name: format!("position limits of joint '{}'", joint.name),
        });
    }
    if lo > hi {
        return Err(ModelError::BadLimit {
            joint: joint.name.clone(),
            reason: format!("lower limit {lo} is above upper limit {hi}"),
        });
    }
    Ok((lo, hi))
}

fn unit_axis(joint: &urdf_rs::Joint) -> Result<Vector3<f64>, ModelError> {
    finite3(&joint.axis.xyz.0, || {
        format!("axis of joint '{}'", joint.name)
    })?;
    let axis = Vector3::from(joint.axis.xyz.0);
    let norm = axis.norm();
    if norm < MIN_AXIS_NORM {
        return Err(ModelError::ZeroAxis {
            joint: joint.name.clone(),
        });
    }
    Ok(axis / norm)
}

/// The locked joints with their values, and whether each joint is moving.
fn lock_joints(
    t: &Tree,
    on_chain: &[bool],
    named: &[JointLock],
) -> Result<(Vec<LockedJoint>, Vec<bool>), ModelError> {
    let joints = &t.robot.joints;
    let mut user: Vec<Option<Option<f64>>> = vec![None; joints.len()];
    for lock in named {
        let &j = t
            .joint_index
            .get(lock.joint)
            .ok_or_else(|| ModelError::UnknownJoint {
                joint: lock.joint.to_string(),
            })?;
        let bad = |reason: String| ModelError::BadLock {
            joint: lock.joint.to_string(),
            reason,
        };
        if user[j].is_some() {
            return Err(bad("it is named twice".into()));
        }
        match t.kinds[j] {
            Kind::Fixed => return Err(bad("it is a fixed joint; there is nothing to lock".into())),
            Kind::MultiDof => {
                if lock.value.is_some() {
                    return Err(bad(format!(
                        "a {} joint is held at its origin and takes no value",
                        type_name(&joints[j])
                    )));
                }
            }
            Kind::Moving(_) => {
                if let Some(v) = lock.value {
                    if !v.is_finite() {
                        return Err(ModelError::NonFinite {
                            name: format!("lock value of joint '{}'", lock.joint),
                        });
                    }
                    let (lo, hi) = limits(&joints[j])?;
                    if v < lo || v > hi {
                        return Err(bad(format!(
                            "lock value {v} is outside its limits [{lo}, {hi}]"
                        )));
                    }
                }
            }
        }
        user[j] = Some(lock.value);
    }
    // Moving: a one-DOF joint on a chain, neither named nor a mimic.
    let mut moving = vec![false; joints.len()];
    let mut reason: Vec<Option<LockReason>> = vec![None; joints.len()];
    for (j, joint) in joints.iter().enumerate() {
        reason[j] = match (t.kinds[j], user[j].is_some()) {
            (Kind::Fixed, _) => None,
            (_, true) => Some(LockReason::Named),
            (Kind::MultiDof, false) => {
                return Err(ModelError::UnsupportedJoint {
                    joint: joint.name.clone(),
                    kind: type_name(joint),
                })
            }
            (Kind::Moving(_), false) if joint.mimic.is_some() => Some(LockReason::Mimic),
            (Kind::Moving(_), false) if !on_chain[j] => Some(LockReason::OffChains),
            (Kind::Moving(_), false) => {
                moving[j] = true;
                None
            }
        };
    }
    // Values: named or default first, then mimics from their leaders.
    let mut value: Vec<Option<f64>> = vec![None; joints.len()];
    for (j, joint) in joints.iter().enumerate() {
        value[j] = match (reason[j], t.kinds[j]) {
            (Some(LockReason::Mimic), _) | (None, _) => None,
            (Some(_), Kind::MultiDof) => Some(0.0),
            (Some(_), _) => match user[j].flatten() {
                Some(v) => Some(v),
                None => {
                    let (lo, hi) = limits(joint)?;
                    Some(0.0f64.clamp(lo, hi))
                }
            },
        };
    }
    // A mimic of a mimic resolves once its leader has: at most one pass per joint.
    for _ in 0..joints.len() {
        let mut pending = false;
        for (j, joint) in joints.iter().enumerate() {
            if reason[j] != Some(LockReason::Mimic) || value[j].is_some() {
                continue;
            }
            let Some(mimic) = &joint.mimic else { continue };
            let leader =
                *t.joint_index
                    .get(mimic.joint.as_str())
                    .ok_or_else(|| ModelError::BadLock {
                        joint: joint.name.clone(),
                        reason: format!(
                            "it mimics joint '{}', which the URDF does not define",
                            mimic.joint
                        ),
                    })?;
            if moving[leader] {
                return Err(ModelError::MimicOfMovingJoint {
                    joint: joint.name.clone(),
                    leader: mimic.joint.clone(),
                });
            }
            match value[leader] {
                Some(v) => {
                    let m = mimic.multiplier.unwrap_or(1.0);
                    let o = mimic.offset.unwrap_or(0.0);
                    if !m.is_finite() || !o.is_finite() {
                        return Err(ModelError::NonFinite {
                            name: format!("mimic multiplier/offset of joint '{}'", joint.name),
                        });
                    }
                    value[j] = Some(m * v + o);
                }
                None => pending = true,
            }
        }
        if !pending {
            break;
        }
    }
    let mut locked = Vec::new();
    for (j, joint) in joints.iter().enumerate() {
        if let Some(r) = reason[j] {
            let v = value[j].ok_or_else(|| ModelError::BadLock {
                joint: joint.name.clone(),
                reason: "its mimic leaders form a cycle".into(),
            })?;
            locked.push(LockedJoint {
                joint: joint.name.clone(),
                kind: type_name(joint),
                value: v,
                reason: r,
            });
        }
    }
    Ok((locked, moving))
}

/// The model of a parsed URDF.
pub(crate) fn build(robot: &urdf_rs::Robot, options: &UrdfOptions) -> Result<Robot, ModelError> {
    let t = tree(robot)?;

    // Which links end the chains.
    let ee_links: Vec<usize> = if options.end_effectors.is_empty() {
        (0..robot.links.len())
            .filter(|&l| t.children[l].is_empty() && l != t.root)
            .collect()
    } else {
        options
            .end_effectors
            .iter()
            .map(|n| {
                t.link_index
                    .get(n)
                    .copied()
                    .ok_or_else(|| ModelError::UnknownLink {
                        link: n.to_string(),
                    })
            })
            .collect::<Result<_, _>>()?
    };
    if ee_links.is_empty() {
        return Err(ModelError::NoEndEffector);
    }
    let paths: Vec<Vec<usize>> = ee_links.iter().map(|&l| t.path(l)).collect();
    let mut on_chain = vec![false; robot.joints.len()];
    for &j in paths.iter().flatten() {
        on_chain[j] = true;
    }
    let (locked, moving) = lock_joints(&t, &on_chain, options.locked)?;

    // The transform of every rigid joint: its origin, then the locked motion.
    let mut rigid: Vec<Option<Transform>> = vec![None; robot.joints.len()];
    let lock_value: HashMap<&str, f64> =
        locked.iter().map(|l| (l.joint.as_str(), l.value)).collect();
    for (j, joint) in robot.joints.iter().enumerate() {
        if moving[j] {
            continue;
        }
        let origin = pose(&joint.origin, &joint.name)?;
        let v = lock_value.get(joint.name.as_str()).copied().unwrap_or(0.0);
        rigid[j] = Some(match t.kinds[j] {
            Kind::Moving(kind) if v != 0.0 => {
                let axis = unit_axis(joint)?;
                origin.compose(&joint_motion(kind, &axis, v))
            }
            _ => origin,
        });
    }

    // Inertials of every link; those that move are checked in `moving_body`.
    let mut inertia_notes = Vec::new();
    let inertials: Vec<Inertial> = robot.links.iter().map(inertial).collect::<Result<_, _>>()?;

    let mut bodies: Vec<Body> = Vec::new();
    let mut chains: Vec<Chain> = Vec::new();
    let mut friction = Vec::new();
    let mut actuators = Vec::new();
    let mut body_of: Vec<Option<usize>> = vec![None; robot.joints.len()];
    for (&ee, path) in ee_links.iter().zip(&paths) {
        // Transform from the current body frame (or the root) to the link reached.
        let mut acc = Transform::identity();
        let mut parent: Option<usize> = None;
        let mut joints = Vec::new();
        for &j in path {
            if let Some(r) = &rigid[j] {
                acc = acc.compose(r);
                continue;
            }
            let index = match body_of[j] {
                Some(index) => index,
                None => {
                    let joint = &robot.joints[j];
                    let origin = acc.compose(&pose(&joint.origin, &joint.name)?);
                    let body = moving_body(
                        &t,
                        &rigid,
                        &inertials,
                        &mut inertia_notes,
                        j,
                        parent,
                        origin,
                    )?;
                    bodies.push(body);
                    let (f, a) = joint_dynamics(joint)?;
                    friction.push(f);
                    actuators.push(a);
                    body_of[j] = Some(bodies.len() - 1);
                    bodies.len() - 1
                }
            };
            joints.push(index);
            parent = Some(index);
            acc = Transform::identity();
        }
        if joints.is_empty() {
            return Err(ModelError::NoMovingJoint {
                link: robot.links[ee].name.clone(),
            });
        }
        chains.push(Chain {
            end_effector: robot.links[ee].name.clone(),
            joints,
            tip: acc,
        });
    }
    // Every moving joint must move some mass, or M is singular.
    let mut subtree_mass: Vec<f64> = bodies.iter().map(|b| b.mass).collect();
    for k in (0..bodies.len()).rev() {
        if subtree_mass[k] <= 0.0 {
            return Err(ModelError::MasslessBody {
                joint: bodies[k].joint.clone(),
                link: bodies[k].link.clone(),
            });
        }
        if let Some(p) = bodies[k].parent {
            subtree_mass[p] += subtree_mass[k];
        }
    }
    Ok(Robot {
        name: robot.name.clone(),
        bodies,
        chains,
        locked,
        inertia_notes,
        gravity: Vector3::new(0.0, 0.0, -GRAVITY),
        friction,
        actuators,
    })
}

/// The motion of a one-DOF joint at position `v`, in its joint frame.
fn joint_motion(kind: JointKind, axis: &Vector3<f64>, v: f64) -> Transform {
    match kind {
        JointKind::Revolute => Transform {
            rotation: axis_angle(axis, v),
            translation: Vector3::zeros(),
        },
        JointKind::Prismatic => Transform {
            rotation: Matrix3::identity(),
            translation: axis * v,
        },
    }
}

#[allow(clippy::too_many_arguments)]
fn moving_body(
    t: &Tree,
    rigid: &[Option<Transform>],
    inertials: &[Inertial],
    notes: &mut Vec<InertiaNote>,
    j: usize,
    parent: Option<usize>,
    origin: Transform,
) -> Result<Body, ModelError> {
    let joint = &t.robot.joints[j];
    let axis = unit_axis(joint)?;
    let Kind::Moving(kind) = t.kinds[j] else {
        return Err(ModelError::UnsupportedJoint {
            joint: joint.name.clone(),
            kind: type_name(joint),
        });
    };
    // Merge the child link and everything welded to it by rigid joints.
    let mut sum = MassSum::default();
    let mut stack = vec![(t.child_link[j], Transform::identity())];
    while let Some((l, body_from_link)) = stack.pop() {
        check_physical(&t.robot.links[l].name, &inertials[l], notes)?;
        sum.add(&body_from_link, &inertials[l]);
        for &cj in &t.children[l] {
            if let Some(r) = &rigid[cj] {
                stack.push((t.child_link[cj], body_from_link.compose(r)));
            }
        }
    }
    let (mass, com, inertia) = sum.finish();
    let (lower, upper) = limits(joint)?;
    Ok(Body {
        joint: joint.name.clone(),
        link: joint.child.link.clone(),
        kind,
        parent,
        origin,
        axis,
        mass,
        com,
        inertia,
        lower,
        upper,
    })
}

/// Friction from `<dynamics damping friction>` and the actuator envelope from
/// `<limit effort velocity>` (effort = stall torque, velocity = no-load speed).
fn joint_dynamics(joint: &urdf_rs::Joint) -> Result<(Friction, Actuator), ModelError> {
    let (effort, velocity) = (joint.limit.effort, joint.limit.velocity);
    if !effort.is_finite() || !velocity.is_finite() {
        return Err(ModelError::NonFinite {
            name: format!("effort/velocity limit of joint '{}'", joint.name),
        });
    }
    if effort <= 0.0 || velocity <= 0.0 {
        return Err(ModelError::BadLimit {
            joint: joint.name.clone(),
            reason: format!(
                "effort {effort} and velocity {velocity} must both be positive: they are the \
                 stall torque and no-load speed of the actuator envelope (eq 52)"
            ),
        });
    }
    let friction = match &joint.dynamics {
        Some(d) => {
            if !d.damping.is_finite()
                || !d.friction.is_finite()
                || d.damping < 0.0
                || d.friction < 0.0
            {
                return Err(ModelError::BadLimit {
                    joint: joint.name.clone(),
                    reason: "dynamics damping and friction must be finite and non-negative".into(),
                });
            }
            Friction {
                viscous: d.damping,
                dynamic: d.friction,
                static_: d.friction,
                stribeck_velocity: DEFAULT_STRIBECK_VELOCITY,
                sign_smoothing: 0.0,
            }
        }
        None => Friction::ZERO,
    };
    Ok((
        friction,
        Actuator {
            stall_torque: effort,
            no_load_speed: velocity,
        },
    ))
}
