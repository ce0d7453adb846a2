openapi: 3.0.3
info:
  title: Adit site server API
  version: 0.1.0
  description: |
    The REST/JSON API of `adit-server` (issue 13): the site's maps and tasks, the fleet,
    missions, schedules, the audit log, backups, mission history and live events.

    Conventions (every route):
    - JSON in and out (`application/json; charset=utf-8`); a map upload is the raw file body
      (`application/octet-stream`).
    - When the server has a token (`[api] token` / `token_env`), every request but
      `GET /api/v1/health` needs `Authorization: Bearer <token>`; none or a wrong one is 401
      and nothing is done. The server binds 127.0.0.1 by default and refuses to start on a
      non-loopback address without a token.
    - One error body everywhere (`Error`). `field` names the request field, query parameter
      or header at fault; `message` says what is accepted.
    - A refused request changes nothing: bodies are checked whole before the first write.
    - Lists take `?limit=` (1..1000, default 100) and `?after=` (the `next` of the page
      before) and answer `{items, next}`; `next` is null on the last page.
    - Times are Unix seconds (double) in fields ending `_s`; `since`/`until` accept Unix
      seconds or ISO 8601 (`2026-12-17T06:00:00Z`). Lengths in metres, angles in radians
      (camera angles in degrees where the name says so), battery as state of charge in [0, 1].
    - Field names are the C++ member names; enums by their lower-case names; a position is
      `[x, y, z]`, a pose `{x, y, z, yaw}`; absent values are null; 64-bit checksums are
      16-digit hex strings.
    - Writes are recorded in the audit log under the actor: the `X-Adit-Actor` header (1..64
      printable characters, no spaces), else `api`.
servers:
  - url: http://127.0.0.1:8470
security:
  - bearer: []

paths:
  /api/v1/health:
    get:
      summary: The server is up
      operationId: health
      security: []
      responses:
        "200":
          description: Up
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Health"

  /api/v1/maps:
    get:
      summary: Every map with its latest version (observed maps included)
      operationId: listMaps
      parameters:
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/after"
      responses:
        "200":
          description: A page of maps
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/MapList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
    post:
      summary: Import a map file as the map's next version
      description: |
        The body is the file. It is imported (point clouds and meshes through the free-space
        derivation, OctoMap trees as they are), stored as `.bt`, with a pathway graph per
        platform, the change from the version before (same resolution) and every task of the
        map re-planned. A file that does not import is 400 (`field` = `body`) and nothing is
        stored. Limited to `[api] max_upload_bytes`.
      operationId: importMap
      parameters:
        - name: name
          in: query
          required: true
          description: The map id (not an observed map's id, `MAP/observed/ROBOT/ASSIGNMENT`)
          schema:
            type: string
            minLength: 1
        - name: format
          in: query
          required: true
          description: The file's extension, by which it is read
          schema:
            type: string
            enum: [pcd, ply, obj, bt, ot]
        - name: up
          in: query
          required: false
          description: |
            The file's up axis (point clouds and meshes; default z). A Y-up file's (x, y, z)
            is the map's (x, -z, y). Anything else is 400 with `field` = `up`.
          schema:
            type: string
            enum: [z, y]
        - name: scale
          in: query
          required: false
          description: |
            Metres per file unit (point clouds and meshes; default m): `m`, `cm`, `mm` or a
            number in [1e-6, 1e6]. Anything else is 400 with `field` = `scale`.
          schema:
            type: string
      requestBody:
        required: true
        content:
          application/octet-stream:
            schema:
              type: string
              format: binary
      responses:
        "201":
          description: The stored version, with how the file was read (`import`)
          content:
            application/json:
              schema:
                allOf:
                  - $ref: "#/components/schemas/MapVersion"
                  - type: object
                    required: [import]
                    properties:
                      import:
                        $ref: "#/components/schemas/ImportReport"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "409":
          $ref: "#/components/responses/Conflict"
        "413":
          $ref: "#/components/responses/PayloadTooLarge"

  /api/v1/maps/{map}:
    parameters:
      - $ref: "#/components/parameters/mapId"
    get:
      summary: A map
      operationId: showMap
      responses:
        "200":
          description: The map
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/MapDetail"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/maps/{map}/versions:
    parameters:
      - $ref: "#/components/parameters/mapId"
    get:
      summary: A map's versions, oldest first
      operationId: listMapVersions
      parameters:
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/after"
      responses:
        "200":
          description: A page of versions
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/MapVersionList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/maps/{map}/versions/{v}:
    parameters:
      - $ref: "#/components/parameters/mapId"
      - name: v
        in: path
        required: true
        description: The version (1, 2, ...)
        schema:
          type: integer
          minimum: 1
    get:
      summary: One version of a map
      operationId: showMapVersion
      responses:
        "200":
          description: The version
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/MapVersion"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/maps/{map}/changes:
    parameters:
      - $ref: "#/components/parameters/mapId"
    get:
      summary: The surface change between two versions
      description: 404 when no change is stored for the pair (versions of different resolution).
      operationId: showMapChange
      parameters:
        - name: from
          in: query
          required: true
          schema:
            type: integer
            minimum: 1
        - name: to
          in: query
          required: true
          description: Above `from`
          schema:
            type: integer
            minimum: 2
      responses:
        "200":
          description: The change
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/MapChange"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/sites:
    post:
      summary: Import a site folder on the server's machine
      description: |
        `DIR/site.json` (format in server/README.md) names maps (files relative to DIR) and
        their tasks: every map is imported, then every task added. A malformed file is 400
        (`field` = `dir`, the message names the JSON path) and nothing is stored; the first
        map or task refused stops the import with its reason, and what was stored before it
        stays.
      operationId: importSite
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/SiteRequest"
      responses:
        "201":
          description: What was stored
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/SiteImport"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "409":
          $ref: "#/components/responses/Conflict"
        "413":
          $ref: "#/components/responses/PayloadTooLarge"
        "415":
          $ref: "#/components/responses/UnsupportedMediaType"

  /api/v1/tasks:
    get:
      summary: Tasks by id
      operationId: listTasks
      parameters:
        - name: map
          in: query
          description: Only the tasks of this map (404 when the map is not known)
          schema:
            type: string
        - name: include_deleted
          in: query
          description: Soft-deleted tasks too (`1`/`true`, `0`/`false`)
          schema:
            type: string
            enum: ["", "0", "1", "false", "true"]
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/after"
      responses:
        "200":
          description: A page of tasks
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/TaskList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
    post:
      summary: Define a task
      description: |
        Validated and stored with a view plan per allowed platform on the current version of
        its map. 404 (`field` = `map`) for an unknown map; 409 (`field` = `roi`) when no
        allowed platform gets a view pose on the ROI.
      operationId: addTask
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/TaskDefinition"
      responses:
        "201":
          description: The stored task
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Task"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "409":
          $ref: "#/components/responses/Conflict"
        "413":
          $ref: "#/components/responses/PayloadTooLarge"
        "415":
          $ref: "#/components/responses/UnsupportedMediaType"

  /api/v1/tasks/{id}:
    parameters:
      - $ref: "#/components/parameters/id"
    get:
      summary: A task (deleted ones too, with `deleted_s`)
      operationId: showTask
      responses:
        "200":
          description: The task
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Task"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
    put:
      summary: Replace a task's definition and re-plan it
      description: 404 (`field` = `id`) for an absent or deleted task; otherwise as POST /api/v1/tasks.
      operationId: editTask
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/TaskDefinition"
      responses:
        "200":
          description: The task as stored now
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Task"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "409":
          $ref: "#/components/responses/Conflict"
        "413":
          $ref: "#/components/responses/PayloadTooLarge"
        "415":
          $ref: "#/components/responses/UnsupportedMediaType"
    delete:
      summary: Soft-delete a task (its history stays)
      operationId: deleteTask
      responses:
        "204":
          description: Deleted
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/tasks/{id}/plan:
    parameters:
      - $ref: "#/components/parameters/id"
    get:
      summary: The task's global view plan on the current version of its map
      description: 404 (`field` = `platform`) when the task has no plan for that platform.
      operationId: showViewPlan
      parameters:
        - name: platform
          in: query
          description: Default the task's platform, else ground
          schema:
            $ref: "#/components/schemas/Platform"
      responses:
        "200":
          description: The plan
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/ViewPlan"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/robots:
    get:
      summary: Robots by id, each its stored record with what the fleet knows now
      description: Robots heard of but not announced yet follow on the last page.
      operationId: listRobots
      parameters:
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/after"
      responses:
        "200":
          description: A page of robots
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/RobotList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"

  /api/v1/robots/{id}:
    parameters:
      - $ref: "#/components/parameters/robotId"
    get:
      summary: A robot
      operationId: showRobot
      responses:
        "200":
          description: The robot
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Robot"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/robots/{id}/commands:
    parameters:
      - $ref: "#/components/parameters/robotId"
    post:
      summary: Send a command to a robot
      description: |
        pause / resume as they are; abort takes its task back and offers it to the others;
        return_home takes its tasks back and holds it (offered no task) until a resume.
        404 for a robot never heard of, 409 when it is not present.
      operationId: commandRobot
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/RobotCommand"
      responses:
        "202":
          description: Sent
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/CommandSent"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "409":
          $ref: "#/components/responses/Conflict"
        "415":
          $ref: "#/components/responses/UnsupportedMediaType"

  /api/v1/missions:
    get:
      summary: Missions created between two times (and with a status), oldest first
      operationId: listMissions
      parameters:
        - $ref: "#/components/parameters/since"
        - $ref: "#/components/parameters/until"
        - name: status
          in: query
          schema:
            $ref: "#/components/schemas/MissionStatus"
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/after"
      responses:
        "200":
          description: A page of missions
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/MissionList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
    post:
      summary: Start a mission with the robots online
      description: |
        404 for an unknown map (`field` = `map`) or task (`field` = `tasks`); 409
        (`field` = `tasks`) for a deleted task, a task of another map, or no task at all.
      operationId: startMission
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/MissionRequest"
      responses:
        "201":
          description: The mission, running
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Mission"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "409":
          $ref: "#/components/responses/Conflict"
        "415":
          $ref: "#/components/responses/UnsupportedMediaType"

  /api/v1/missions/{id}:
    parameters:
      - $ref: "#/components/parameters/id"
    get:
      summary: A mission with its assignments and, while it runs, its tasks' live states
      operationId: showMission
      responses:
        "200":
          description: The mission
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/MissionDetail"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/missions/{id}/report:
    parameters:
      - $ref: "#/components/parameters/id"
    get:
      summary: The mission report, one self-contained HTML page
      description: |
        Made from the database for a mission in any state: a top view of the map (floor
        plan, ROIs, view poses, each robot's path with adaptive-tracking segments), each
        run's time series as SVG charts (viewing distance vs d_view, Gamma_s vs the
        threshold, RMSE before/after alignment, utility; at most 2,000 points per line),
        tables of tasks, robots and events, and for routine monitoring the tasks' earlier
        runs and the map change since the last visit. No script and no external resource:
        it opens offline. Every string from the database is HTML-escaped.
      operationId: missionReport
      responses:
        "200":
          description: The report
          content:
            text/html:
              schema:
                type: string
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/missions/{id}/cancel:
    parameters:
      - $ref: "#/components/parameters/id"
    post:
      summary: Cancel a running mission
      description: |
        Its open assignments are revoked (their robots stop), its queued tasks dropped, and it
        is stored aborted. 409 when the mission is not running.
      operationId: cancelMission
      responses:
        "200":
          description: The mission, aborted
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Mission"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "409":
          $ref: "#/components/responses/Conflict"

  /api/v1/schedules:
    get:
      summary: Schedules by id
      operationId: listSchedules
      parameters:
        - name: include_deleted
          in: query
          schema:
            type: string
            enum: ["", "0", "1", "false", "true"]
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/after"
      responses:
        "200":
          description: A page of schedules
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/ScheduleList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
    post:
      summary: A recurring mission
      description: |
        `every` is parsed (400 naming `every`, listing the accepted forms) and stored in its
        canonical form as `spec`; the first run is due at creation for the interval forms,
        at the next HH:MM (UTC) otherwise. 404 for an unknown map (`field` = `map`) or a task
        that does not exist or is deleted (`field` = `tasks`).
      operationId: addSchedule
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/ScheduleRequest"
      responses:
        "201":
          description: The stored schedule, enabled
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Schedule"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "415":
          $ref: "#/components/responses/UnsupportedMediaType"

  /api/v1/schedules/{id}:
    parameters:
      - $ref: "#/components/parameters/id"
    get:
      summary: A schedule (deleted ones too, with `deleted_s`)
      operationId: showSchedule
      responses:
        "200":
          description: The schedule
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Schedule"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
    patch:
      summary: Enable or disable a schedule
      operationId: enableSchedule
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/SchedulePatch"
      responses:
        "200":
          description: The schedule as stored now
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Schedule"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "415":
          $ref: "#/components/responses/UnsupportedMediaType"
    delete:
      summary: Soft-delete a schedule (it never runs again)
      operationId: deleteSchedule
      responses:
        "204":
          description: Deleted
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/events/log:
    get:
      summary: The audit log (every decision and write), oldest first
      operationId: listEvents
      parameters:
        - $ref: "#/components/parameters/since"
        - $ref: "#/components/parameters/until"
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/after"
      responses:
        "200":
          description: A page of events
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/EventList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"

  /api/v1/backup:
    post:
      summary: A consistent copy of the database, taken while the server runs
      operationId: backup
      responses:
        "200":
          description: The SQLite database file
          content:
            application/vnd.sqlite3:
              schema:
                type: string
                format: binary
        "401":
          $ref: "#/components/responses/Unauthorized"
        "500":
          $ref: "#/components/responses/Internal"

  /api/v1/events:
    get:
      summary: Live events as Server-Sent Events
      description: |
        Each event's SSE `id:` is its number (1, 2, ... per server run), `event:` its type and
        `data:` its JSON on one line:
        - `robot.state` {robot_id, availability, present, platform, battery, pose, phase, mode,
          assignment_id}: on a change of availability, phase or assignment, else at most 1 Hz
          per robot;
        - `progress`: a ProgressSample with `mission_id` and `task_id`;
        - `decision` {id (the audit-log event's), level, actor, action, subject, detail}: every
          decision the server logs (allocation with the traversable distance, revoke, ...);
          those about a mission add `mission_id`, and about its tasks `task_id`, `robot_id`,
          `assignment_id` where there is one: `assignment.dispatch` with
          `traversable_distance` (m, from the robot's position to the task), `assignment.revoke`
          and `task.reoffer` with `reason`;
        - `task.finished`: a TaskResult with `mission_id`;
        - `robot.lost` {robot_id, last_heard_s, lease_s, pose, battery};
        - `mission.ended` {mission_id, status, completed, not_done, reason};
        - `map.changed`: a MapChange (an imported version that changed the map).
        The stream opens with `retry: 2000` and a comment and sends a `: keep-alive` comment
        after 15 s without an event. `Last-Event-ID` (or `last_event_id`) replays what the
        server still holds (its last 1024 events) after that id; an id of an earlier run
        replays all it holds.
      operationId: liveEvents
      parameters:
        - name: types
          in: query
          description: Comma-separated event types; all when absent
          schema:
            type: string
        - name: Last-Event-ID
          in: header
          schema:
            type: string
        - name: last_event_id
          in: query
          description: As the Last-Event-ID header, for clients that cannot set headers
          schema:
            type: integer
            minimum: 0
      responses:
        "200":
          description: The event stream (until the client or the server ends it)
          content:
            text/event-stream:
              schema:
                type: string
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "503":
          description: Too many live streams open (each holds a request thread)
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Error"
        "401":
          $ref: "#/components/responses/Unauthorized"

  /api/v1/history/tasks/{id}/runs:
    parameters:
      - $ref: "#/components/parameters/id"
    get:
      summary: Every run of a task, newest first
      operationId: taskRuns
      parameters:
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/after"
      responses:
        "200":
          description: A page of runs
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/TaskRunList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/history/tasks/{id}/series:
    parameters:
      - $ref: "#/components/parameters/id"
    get:
      summary: The progress samples of every run of a task between two times, by time
      operationId: taskSeries
      parameters:
        - $ref: "#/components/parameters/since"
        - $ref: "#/components/parameters/until"
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/after"
      responses:
        "200":
          description: A page of samples
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/SampleList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/history/tasks/{id}/dropped:
    parameters:
      - $ref: "#/components/parameters/id"
    get:
      summary: The view poses dropped in every run of a task, by plan index
      operationId: taskDroppedViews
      parameters:
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/after"
      responses:
        "200":
          description: A page of dropped views
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/DroppedViewList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/history/robots/{id}/runs:
    parameters:
      - $ref: "#/components/parameters/robotId"
    get:
      summary: A robot's runs, newest first
      operationId: robotRuns
      parameters:
        - name: failures
          in: query
          description: Only the runs that did not complete
          schema:
            type: string
            enum: ["", "0", "1", "false", "true"]
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/after"
      responses:
        "200":
          description: A page of runs
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/TaskRunList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/history/assignments/{id}/progress:
    parameters:
      - name: id
        in: path
        required: true
        description: The assignment id
        schema:
          type: string
    get:
      summary: The progress samples of one assignment, by seq
      operationId: assignmentProgress
      parameters:
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/after"
      responses:
        "200":
          description: A page of samples
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/SampleList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"

  /api/v1/history/views:
    get:
      summary: Samples (views) inside a region between two times, by time
      operationId: viewsIn
      parameters:
        - $ref: "#/components/parameters/near"
        - $ref: "#/components/parameters/radius"
        - $ref: "#/components/parameters/box"
        - $ref: "#/components/parameters/since"
        - $ref: "#/components/parameters/until"
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/after"
      responses:
        "200":
          description: A page of views
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/ViewHitList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"

  /api/v1/history/runs:
    get:
      summary: Runs with a sample inside a region between two times, by first match
      operationId: runsIn
      parameters:
        - $ref: "#/components/parameters/near"
        - $ref: "#/components/parameters/radius"
        - $ref: "#/components/parameters/box"
        - $ref: "#/components/parameters/since"
        - $ref: "#/components/parameters/until"
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/after"
      responses:
        "200":
          description: A page of runs
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/RunHitList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"

components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: The server's `[api] token` (or the variable `[api] token_env` names)

  parameters:
    limit:
      name: limit
      in: query
      description: Items per page
      schema:
        type: integer
        minimum: 1
        maximum: 1000
        default: 100
    after:
      name: after
      in: query
      description: The `next` of the page before (opaque)
      schema:
        type: string
    since:
      name: since
      in: query
      description: From this time on (Unix seconds or ISO 8601)
      schema:
        type: string
    until:
      name: until
      in: query
      description: Up to this time (Unix seconds or ISO 8601); not before `since`
      schema:
        type: string
    id:
      name: id
      in: path
      required: true
      schema:
        type: integer
        format: int64
        minimum: 1
    mapId:
      name: map
      in: path
      required: true
      description: The map id
      schema:
        type: string
    robotId:
      name: id
      in: path
      required: true
      description: The robot id
      schema:
        type: string
    near:
      name: near
      in: query
      description: "`x,y,z` of the centre of a sphere (with `radius`), m"
      schema:
        type: string
    radius:
      name: radius
      in: query
      description: Radius of the sphere around `near`, m
      schema:
        type: number
    box:
      name: box
      in: query
      description: "`x0,y0,z0,x1,y1,z1`, the corners of an axis-aligned box, m (instead of near)"
      schema:
        type: string

  responses:
    BadRequest:
      description: Malformed JSON, a missing or invalid field, query parameter or header (`field` names it)
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    Unauthorized:
      description: No bearer token or a wrong one (nothing was done)
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    NotFound:
      description: An unknown id (`field` names the parameter)
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    Conflict:
      description: The change contradicts what is stored or running
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    PayloadTooLarge:
      description: The body is over the server's limit
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    UnsupportedMediaType:
      description: A body that is not application/json
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    Internal:
      description: The database failed (the message names it)
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"

  schemas:
    Error:
      type: object
      required: [code, message, field]
      properties:
        code:
          type: string
          enum: [bad_request, unauthorized, not_found, conflict, payload_too_large,
                 unsupported_media_type, method_not_allowed, internal, unavailable]
        message:
          type: string
        field:
          type: string
          nullable: true

    ListEnvelope:
      type: object
      required: [items, next]
      properties:
        items:
          type: array
          items: {}
        next:
          type: string
          nullable: true
          description: The cursor of the next page (`?after=`); null on the last page

    Health:
      type: object
      required: [status, version, schema_version]
      properties:
        status:
          type: string
          enum: [ok]
        version:
          type: string
        schema_version:
          type: integer

    Vec3:
      type: array
      description: "[x, y, z], m"
      minItems: 3
      maxItems: 3
      items:
        type: number

    Pose:
      type: object
      required: [x, y, z, yaw]
      properties:
        x:
          type: number
        y:
          type: number
        z:
          type: number
        yaw:
          type: number
          description: rad

    Platform:
      type: string
      enum: [ground, aerial]

    Camera:
      type: object
      required: [alpha_deg, beta_deg, d_view, gamma_h, gamma_v]
      additionalProperties: false
      properties:
        alpha_deg:
          type: number
          description: Horizontal field of view, degrees
        beta_deg:
          type: number
          description: Vertical field of view, degrees
        d_view:
          type: number
          description: Viewing distance, m
        gamma_h:
          type: number
          description: Horizontal overlap, [0, 1)
        gamma_v:
          type: number
          description: Vertical overlap, [0, 1)

    PlatformLimits:
      type: object
      properties:
        kind:
          $ref: "#/components/schemas/Platform"
        camera_z_min:
          type: number
        camera_z_max:
          type: number
        max_speed:
          type: number
        max_accel:
          type: number
        max_yaw_rate:
          type: number
        radius:
          type: number
        height:
          type: number

    MapVersion:
      type: object
      required: [map_id, version, format, resolution, checksum, size_bytes, provenance, created_s]
      properties:
        map_id:
          type: string
        version:
          type: integer
        format:
          type: string
          description: The stored encoding (bt)
        resolution:
          type: number
          description: Voxel edge, m
        checksum:
          type: string
          description: 64-bit checksum of the stored bytes, 16 hex digits
        size_bytes:
          type: integer
        provenance:
          type: object
          properties:
            imported_file:
              type: string
              nullable: true
            mission:
              type: integer
              nullable: true
              description: The mission whose robots observed it
        created_s:
          type: number

    ImportReport:
      type: object
      description: |
        How an imported file was read (shared/mapping/README.md, "Import"): the counts read,
        the points dropped and why (e.g. detached from the rest by an empty slab wider than
        20 m), the points used. For `.bt`/`.ot` the counts are 0.
      required: [format, up, scale, points_read, triangles_read, points_used, dropped, extent, summary]
      properties:
        format:
          type: string
        up:
          type: string
          enum: [z, y]
        scale:
          type: number
          description: Metres per file unit, as applied
        points_read:
          type: integer
          description: Points of a cloud, vertices of a mesh
        triangles_read:
          type: integer
        points_used:
          type: integer
          description: Points the map was built from (a mesh - one per occupied voxel)
        dropped:
          type: array
          items:
            type: object
            required: [reason, count]
            properties:
              reason:
                type: string
              count:
                type: integer
        extent:
          type: object
          nullable: true
          description: Box of the points used, m, in the map's frame
          properties:
            min:
              type: array
              items:
                type: number
            max:
              type: array
              items:
                type: number
        summary:
          type: string

    MapSummary:
      type: object
      required: [map_id, latest]
      properties:
        map_id:
          type: string
        latest:
          allOf:
            - $ref: "#/components/schemas/MapVersion"
          nullable: true

    MapDetail:
      type: object
      required: [map_id, latest, versions_count]
      properties:
        map_id:
          type: string
        latest:
          $ref: "#/components/schemas/MapVersion"
        versions_count:
          type: integer

    MapChange:
      type: object
      properties:
        map_id:
          type: string
        from_version:
          type: integer
        to_version:
          type: integer
        added:
          type: integer
          description: Voxels occupied now that were not
        removed:
          type: integer
          description: Voxels occupied before that are not now
        changed:
          type: integer
        regions:
          type: array
          items:
            type: object
            properties:
              min:
                $ref: "#/components/schemas/Vec3"
              max:
                $ref: "#/components/schemas/Vec3"

    SiteRequest:
      type: object
      required: [dir]
      additionalProperties: false
      properties:
        dir:
          type: string
          description: Absolute path of a folder on the server's machine holding site.json

    SiteImport:
      type: object
      properties:
        maps:
          type: array
          items:
            $ref: "#/components/schemas/MapVersion"
        task_ids:
          type: array
          items:
            type: integer

    TaskDefinition:
      type: object
      required: [map, name, roi]
      additionalProperties: false
      properties:
        map:
          type: string
          description: The map the ROI is on
        name:
          type: string
          minLength: 1
        roi:
          type: array
          description: Vertices of a planar polygon on the map (at least 3, not collinear)
          minItems: 3
          items:
            $ref: "#/components/schemas/Vec3"
        camera:
          $ref: "#/components/schemas/Camera"
        priority:
          type: integer
          default: 0
          description: Larger first
        platform:
          allOf:
            - $ref: "#/components/schemas/Platform"
          nullable: true
          description: The platform that must do it; null or absent for either
        deviation_threshold:
          type: number
          default: 0.5
          description: Gamma_t, in (0, 1)
        horizon:
          type: integer
          default: 8
          minimum: 1

    Task:
      type: object
      properties:
        id:
          type: integer
        map_id:
          type: string
        name:
          type: string
        roi:
          type: array
          items:
            $ref: "#/components/schemas/Vec3"
        camera:
          $ref: "#/components/schemas/Camera"
        priority:
          type: integer
        platform:
          allOf:
            - $ref: "#/components/schemas/Platform"
          nullable: true
        deviation_threshold:
          type: number
        horizon:
          type: integer
        status:
          type: string
          enum: [active, suspended, retired]
        created_s:
          type: number
        updated_s:
          type: number
        deleted_s:
          type: number
          nullable: true

    ViewPlan:
      type: object
      properties:
        task_id:
          type: integer
        map_version:
          type: integer
        platform:
          $ref: "#/components/schemas/Platform"
        poses:
          type: array
          items:
            $ref: "#/components/schemas/Pose"
        created_s:
          type: number

    TaskPhase:
      type: string
      enum: [idle, navigating, inspecting, returning, paused, done]

    Robot:
      type: object
      properties:
        robot_id:
          type: string
        platform:
          allOf:
            - $ref: "#/components/schemas/Platform"
          nullable: true
        limits:
          allOf:
            - $ref: "#/components/schemas/PlatformLimits"
          nullable: true
        sensors:
          type: string
          nullable: true
        software_version:
          type: string
          nullable: true
        availability:
          type: string
          enum: [available, unknown, lost, low_battery, conflict, held, offline]
        present:
          type: boolean
        battery:
          type: number
          nullable: true
        pose:
          allOf:
            - $ref: "#/components/schemas/Pose"
          nullable: true
        home:
          allOf:
            - $ref: "#/components/schemas/Pose"
          nullable: true
        phase:
          allOf:
            - $ref: "#/components/schemas/TaskPhase"
          nullable: true
        mode:
          type: string
          enum: [global, adaptive]
          nullable: true
        assignment_id:
          type: string
          nullable: true
        epoch:
          type: integer
          nullable: true
        first_seen_s:
          type: number
          nullable: true
        last_seen_s:
          type: number
          nullable: true

    RobotCommand:
      type: object
      required: [kind]
      additionalProperties: false
      properties:
        kind:
          type: string
          enum: [pause, resume, abort, return_home]

    CommandSent:
      type: object
      required: [command_id]
      properties:
        command_id:
          type: integer

    MissionStatus:
      type: string
      enum: [planned, running, completed, aborted, failed]

    MissionRequest:
      type: object
      required: [map]
      additionalProperties: false
      properties:
        name:
          type: string
          description: Label; default "mission on <map>"
        map:
          type: string
        tasks:
          type: array
          description: Task ids; absent or empty for every active task of the map
          items:
            type: integer
            minimum: 1

    Mission:
      type: object
      properties:
        id:
          type: integer
        name:
          type: string
        map_id:
          type: string
        map_version:
          type: integer
        task_ids:
          type: array
          items:
            type: integer
        requested_by:
          type: string
        status:
          $ref: "#/components/schemas/MissionStatus"
        created_s:
          type: number
        started_s:
          type: number
          nullable: true
        ended_s:
          type: number
          nullable: true

    Assignment:
      type: object
      properties:
        assignment_id:
          type: string
        mission_id:
          type: integer
        task_id:
          type: integer
        robot_id:
          type: string
        epoch:
          type: integer
        rank:
          type: integer
        traversable_distance:
          type: number
          description: m, along the pathway graph
        status:
          type: string
          enum: [pending, active, completed, unreachable, aborted, failed, refused, revoked]
        created_s:
          type: number
        started_s:
          type: number
          nullable: true
        ended_s:
          type: number
          nullable: true
        reason:
          type: string
          nullable: true

    MissionState:
      type: object
      properties:
        mission_id:
          type: integer
        map_id:
          type: string
        map_version:
          type: integer
        tasks:
          type: array
          items:
            type: object
            properties:
              task_id:
                type: integer
              phase:
                type: string
                enum: [pending, queued, assigned, done, given_up]
              robot_id:
                type: string
                nullable: true
              assignment_id:
                type: string
                nullable: true
              reason:
                type: string
                nullable: true
              views_visited:
                type: integer
                description: Of the open or last assignment, as last reported
              views_planned:
                type: integer
                description: Of the open or last assignment, as last reported

    MissionDetail:
      allOf:
        - $ref: "#/components/schemas/Mission"
        - type: object
          properties:
            assignments:
              type: array
              items:
                $ref: "#/components/schemas/Assignment"
            live:
              allOf:
                - $ref: "#/components/schemas/MissionState"
              nullable: true
              description: The coordinator's view while the mission runs; null once it ended

    ScheduleRequest:
      type: object
      required: [name, every, map]
      additionalProperties: false
      properties:
        name:
          type: string
          minLength: 1
        every:
          type: string
          description: |
            "every N min", "every N h", "every day at HH:MM", "every <weekday> at HH:MM"
            (UTC, case-insensitive)
        map:
          type: string
        tasks:
          type: array
          description: Task ids; absent or empty for every active task of the map at run time
          items:
            type: integer
            minimum: 1

    SchedulePatch:
      type: object
      required: [enabled]
      additionalProperties: false
      properties:
        enabled:
          type: boolean

    Schedule:
      type: object
      properties:
        id:
          type: integer
        name:
          type: string
        spec:
          type: string
          description: The canonical recurrence
        map_id:
          type: string
        task_ids:
          type: array
          items:
            type: integer
        created_by:
          type: string
        next_due_s:
          type: number
        enabled:
          type: boolean
        last_run_s:
          type: number
          nullable: true
        last_mission:
          type: integer
          nullable: true
        created_s:
          type: number
        deleted_s:
          type: number
          nullable: true

    Event:
      type: object
      properties:
        id:
          type: integer
        stamp_s:
          type: number
        actor:
          type: string
        action:
          type: string
        subject:
          type: string
        detail:
          type: string

    TaskResult:
      type: object
      properties:
        robot_id:
          type: string
        assignment_id:
          type: string
        epoch:
          type: integer
        task_id:
          type: integer
        status:
          type: string
          enum: [completed, unreachable, aborted, failed, refused]
        reason:
          type: string
          nullable: true
        duration_s:
          type: number
        path_length:
          type: number
        views_visited:
          type: integer
        views_planned:
          type: integer
        mean_utility:
          type: number
          nullable: true
        min_utility:
          type: number
          nullable: true
        rms_distance_error:
          type: number
          nullable: true
        adaptive_share:
          type: number
        views_dropped:
          type: integer
        coverage_at_spec:
          type: number
          nullable: true
          description: >-
            Share of the ROI's surface seen at least once within spec (viewing distance
            within d_view +- 0.25 m, incidence <= 45 deg, GSD <= 1.25 x planned), the agent's
            estimate from its depth images, [0, 1]; null when not measured
        mean_gsd_mm:
          type: number
          nullable: true
          description: Mean ground sampling distance of the views on the ROI, mm per pixel
        max_gsd_mm:
          type: number
          nullable: true
          description: Largest ground sampling distance of a view on the ROI, mm per pixel
        settle_time_s:
          type: number
          nullable: true
          description: >-
            Time from the first view-taking tick until the viewing-distance error stays
            below 0.25 m, s; null when it never does
        steady_rms_error:
          type: number
          nullable: true
          description: RMS viewing-distance error after settle_time_s, m; null when unsettled
        dropped:
          type: array
          items:
            type: object
            properties:
              plan_index:
                type: integer
              reason:
                $ref: "#/components/schemas/DropReason"
              detail:
                type: string

    DropReason:
      type: string
      enum: [in_collision, unreachable, no_progress, other]

    TaskRun:
      type: object
      properties:
        assignment:
          $ref: "#/components/schemas/Assignment"
        result:
          allOf:
            - $ref: "#/components/schemas/TaskResult"
          nullable: true

    Sample:
      type: object
      description: A progress sample of an assignment
      properties:
        robot_id:
          type: string
        assignment_id:
          type: string
        epoch:
          type: integer
        seq:
          type: integer
        stamp_s:
          type: number
        phase:
          $ref: "#/components/schemas/TaskPhase"
        pose:
          $ref: "#/components/schemas/Pose"
        mode:
          type: string
          enum: [global, adaptive]
        gamma_s:
          type: number
        viewing_distance:
          type: number
          nullable: true
        viewing_distance_error:
          type: number
          nullable: true
        utility:
          type: number
          nullable: true
        rmse_before:
          type: number
        rmse_after:
          type: number
        views_visited:
          type: integer
        views_planned:
          type: integer
        path_length:
          type: number
        views_dropped:
          type: integer
        taking_view:
          type: boolean
          description: >-
            The tick took a view (inspecting, not on a detour); only these count in the
            measures
        coverage:
          type: number
          nullable: true
          description: Coverage at spec so far (agent's estimate), [0, 1]
        gsd_mm:
          type: number
          nullable: true
          description: Ground sampling distance of the latest view, mm per pixel

    DroppedView:
      type: object
      properties:
        assignment_id:
          type: string
        robot_id:
          type: string
        recorded_s:
          type: number
        plan_index:
          type: integer
        reason:
          $ref: "#/components/schemas/DropReason"
        detail:
          type: string

    ViewHit:
      type: object
      properties:
        mission_id:
          type: integer
        task_id:
          type: integer
        sample:
          $ref: "#/components/schemas/Sample"

    RunHit:
      type: object
      properties:
        mission_id:
          type: integer
        task_id:
          type: integer
        assignment_id:
          type: string
        robot_id:
          type: string
        samples:
          type: integer
        first_s:
          type: number
        last_s:
          type: number

    MapList:
      allOf:
        - $ref: "#/components/schemas/ListEnvelope"
        - properties:
            items:
              items:
                $ref: "#/components/schemas/MapSummary"
    MapVersionList:
      allOf:
        - $ref: "#/components/schemas/ListEnvelope"
        - properties:
            items:
              items:
                $ref: "#/components/schemas/MapVersion"
    TaskList:
      allOf:
        - $ref: "#/components/schemas/ListEnvelope"
        - properties:
            items:
              items:
                $ref: "#/components/schemas/Task"
    RobotList:
      allOf:
        - $ref: "#/components/schemas/ListEnvelope"
        - properties:
            items:
              items:
                $ref: "#/components/schemas/Robot"
    MissionList:
      allOf:
        - $ref: "#/components/schemas/ListEnvelope"
        - properties:
            items:
              items:
                $ref: "#/components/schemas/Mission"
    ScheduleList:
      allOf:
        - $ref: "#/components/schemas/ListEnvelope"
        - properties:
            items:
              items:
                $ref: "#/components/schemas/Schedule"
    EventList:
      allOf:
        - $ref: "#/components/schemas/ListEnvelope"
        - properties:
            items:
              items:
                $ref: "#/components/schemas/Event"
    TaskRunList:
      allOf:
        - $ref: "#/components/schemas/ListEnvelope"
        - properties:
            items:
              items:
                $ref: "#/components/schemas/TaskRun"
    SampleList:
      allOf:
        - $ref: "#/components/schemas/ListEnvelope"
        - properties:
            items:
              items:
                $ref: "#/components/schemas/Sample"
    DroppedViewList:
      allOf:
        - $ref: "#/components/schemas/ListEnvelope"
        - properties:
            items:
              items:
                $ref: "#/components/schemas/DroppedView"
    ViewHitList:
      allOf:
        - $ref: "#/components/schemas/ListEnvelope"
        - properties:
            items:
              items:
                $ref: "#/components/schemas/ViewHit"
    RunHitList:
      allOf:
        - $ref: "#/components/schemas/ListEnvelope"
        - properties:
            items:
              items:
                $ref: "#/components/schemas/RunHit"
