; wipecli's symbolic wiping domain (Leidner et al., Sec. 3; the README explains the task file it is used with).
;
; A wiping goal is a desired state change of a medium on a surface:
; (absorbed ?m ?s), (collected ?m ?s) or (skimmed ?m ?s). The problem that
; wipecli generates from a task file declares the tools, surfaces and media as
; objects and states, per medium, (on ?m ?s) and its kind, (liquid ?m) or
; (granular ?m); per tool and medium, (can-absorb ?t ?m) and (can-push ?t ?m)
; as the tool's `can_absorb` / `can_push` kinds allow; and (hand-free).
;
; Plain STRIPS with types (no negative preconditions, no conditional effects)
; so that the pyperplan engine of unified-planning solves it. The robot holds
; one tool at a time: changing tools is a release followed by a grasp.

(define (domain wiping)
  (:requirements :strips :typing)

  (:types tool medium surface)

  (:predicates
    (on ?m - medium ?s - surface)         ; particles of ?m lie on ?s
    (absorbed ?m - medium ?s - surface)   ; ?m was soaked up from ?s (Eq. 4)
    (collected ?m - medium ?s - surface)  ; ?m was pushed to the goal node of ?s (Eq. 5)
    (skimmed ?m - medium ?s - surface)    ; ?m was pushed off an edge of ?s (Eq. 6)
    (liquid ?m - medium)
    (granular ?m - medium)
    (can-absorb ?t - tool ?m - medium)    ; the tool's can_absorb kinds include ?m's kind
    (can-push ?t - tool ?m - medium)      ; the tool's can_push kinds include ?m's kind
    (holding ?t - tool)
    (hand-free))

  (:action grasp
    :parameters (?t - tool)
    :precondition (hand-free)
    :effect (and (holding ?t) (not (hand-free))))

  (:action release
    :parameters (?t - tool)
    :precondition (holding ?t)
    :effect (and (hand-free) (not (holding ?t))))

  ; The three goal states are end states of the medium that exclude each
  ; other: absorbed (in the tool), collected (at the goal node, still on the
  ; surface), skimmed (off the surface). Absorbing takes the medium off the
  ; surface (Eq. 4: the goal distribution is empty), so it deletes (on ?m ?s)
  ; as skim does, and both undo an earlier collect. Asking for two of them for
  ; one medium is therefore unachievable, as it is physically.
  (:action absorb
    :parameters (?t - tool ?m - medium ?s - surface)
    :precondition (and (holding ?t) (can-absorb ?t ?m) (on ?m ?s))
    :effect (and (absorbed ?m ?s) (not (on ?m ?s)) (not (collected ?m ?s))))

  ; Collecting gathers the medium at the surface's goal node: it stays on the
  ; surface, so (on ?m ?s) still holds afterwards.
  (:action collect
    :parameters (?t - tool ?m - medium ?s - surface)
    :precondition (and (holding ?t) (can-push ?t ?m) (on ?m ?s))
    :effect (collected ?m ?s))

  ; Skimming pushes the medium off the surface's edges: it is no longer on it
  ; (nor collected there).
  (:action skim
    :parameters (?t - tool ?m - medium ?s - surface)
    :precondition (and (holding ?t) (can-push ?t ?m) (on ?m ?s))
    :effect (and (skimmed ?m ?s) (not (on ?m ?s)) (not (collected ?m ?s)))))
