#!/usr/bin/python3
"""Reads a bag the project wrote with python3-rosbag and checks its topics,
types and message counts: check_bag.py BAG TOPIC=TYPE:COUNT ...
(COUNT may be '+' for at least one); DELETES=N: the number of DELETE
markers on /anchoring/world. Exits 77 when rosbag is missing."""
import sys

try:
    import rosbag
except ImportError:
    print("python3-rosbag is not installed (scripts/setup.sh installs it)")
    sys.exit(77)


def main():
    path, specs = sys.argv[1], sys.argv[2:]
    deletes = None  # DELETES=N: DELETE markers expected on /anchoring/world
    for spec in list(specs):
        if spec.startswith("DELETES="):
            deletes = int(spec.split("=", 1)[1])
            specs.remove(spec)
    info = rosbag.Bag(path).get_type_and_topic_info()
    topics = info.topics
    ok = True
    for spec in specs:
        topic, rest = spec.split("=", 1)
        msg_type, count = rest.rsplit(":", 1)
        if topic not in topics:
            print(f"{path}: no topic {topic} (topics: {sorted(topics)})")
            ok = False
            continue
        t = topics[topic]
        if t.msg_type != msg_type:
            print(f"{path}: {topic} is {t.msg_type}, expected {msg_type}")
            ok = False
        if (count == "+" and t.message_count < 1) or (count != "+" and t.message_count != int(count)):
            print(f"{path}: {topic} has {t.message_count} messages, expected {count}")
            ok = False
    extra = set(topics) - {s.split("=", 1)[0] for s in specs}
    if extra:
        print(f"{path}: unexpected topics {sorted(extra)}")
        ok = False
    # Every message decodes, and the detection texts are JSON keyed by category.
    import json
    bag = rosbag.Bag(path)
    categories = None
    deleted = 0
    for topic, msg, _ in bag.read_messages():
        if topic == "/anchoring/world":
            deleted += sum(1 for m in msg.markers if m.action == 2)
        if topic == "/anchoring/recording":
            line = json.loads(msg.data)
            if line["type"] == "header":
                categories = line["categories"]
        if topic == "/anchoring/detections":
            for m in msg.markers:
                if m.type == 1 and m.action == 0:
                    conf = json.loads(m.text)
                    if categories is not None and list(conf) != categories:
                        print(f"{path}: marker text keys {list(conf)} are not the categories {categories}")
                        ok = False
                        break
    if deletes is not None and deleted != deletes:
        print(f"{path}: {deleted} DELETE markers, expected {deletes}")
        ok = False
    if ok:
        print(f"{path}: {len(topics)} topics as expected")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
