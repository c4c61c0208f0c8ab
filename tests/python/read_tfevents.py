#!/usr/bin/env python3
"""Reads a TensorBoard event file independently of latentslam's writer, and prints its events as
JSON lines: {"step", "wall_time", "file_version"?, "session_log"?, "scalars": {tag: value},
"images": {tag: {"height", "width", "colorspace", "png_bytes", "png_crc32"}}}.

The records' framing and CRCs are checked here (CRC-32C written out below, not the writer's);
the Event messages are parsed by the protobuf library (Debian's python3-protobuf) from
descriptors of tensorflow/core/util/event.proto and summary.proto (the fields read here), built
in code so that neither TensorFlow nor protoc is needed. Exit 1 with a message on any error.

usage: read_tfevents.py EVENT_FILE
"""
import json
import struct
import sys
import zlib

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory


def crc32c(data):
    crc = 0xFFFFFFFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF


def masked(data):
    crc = crc32c(data)
    return (((crc >> 15) | (crc << 17)) + 0xA282EAD8) & 0xFFFFFFFF


F = descriptor_pb2.FieldDescriptorProto


def message(file, name, fields):
    m = file.message_type.add(name=name)
    for number, field_name, kind, label, type_name in fields:
        f = m.field.add(name=field_name, number=number, type=kind, label=label)
        if type_name:
            f.type_name = type_name
    return m


def event_class():
    file = descriptor_pb2.FileDescriptorProto(name="lslam_tfevents.proto", package="tensorflow", syntax="proto3")
    opt, rep = F.LABEL_OPTIONAL, F.LABEL_REPEATED
    message(file, "Image", [(1, "height", F.TYPE_INT32, opt, None), (2, "width", F.TYPE_INT32, opt, None),
                            (3, "colorspace", F.TYPE_INT32, opt, None),
                            (4, "encoded_image_string", F.TYPE_BYTES, opt, None)])
    message(file, "Value", [(1, "tag", F.TYPE_STRING, opt, None), (2, "simple_value", F.TYPE_FLOAT, opt, None),
                            (4, "image", F.TYPE_MESSAGE, opt, ".tensorflow.Image")])
    message(file, "Summary", [(1, "value", F.TYPE_MESSAGE, rep, ".tensorflow.Value")])
    message(file, "SessionLog", [(1, "status", F.TYPE_INT32, opt, None), (2, "checkpoint_path", F.TYPE_STRING, opt, None),
                                 (3, "msg", F.TYPE_STRING, opt, None)])
    message(file, "Event", [(1, "wall_time", F.TYPE_DOUBLE, opt, None), (2, "step", F.TYPE_INT64, opt, None),
                            (3, "file_version", F.TYPE_STRING, opt, None),
                            (5, "summary", F.TYPE_MESSAGE, opt, ".tensorflow.Summary"),
                            (6, "session_log", F.TYPE_MESSAGE, opt, ".tensorflow.SessionLog")])
    pool = descriptor_pool.DescriptorPool()
    pool.Add(file)
    descriptor = pool.FindMessageTypeByName("tensorflow.Event")
    if hasattr(message_factory, "GetMessageClass"):
        return message_factory.GetMessageClass(descriptor)
    return message_factory.MessageFactory(pool).GetPrototype(descriptor)


def main(path):
    Event = event_class()
    data = open(path, "rb").read()
    at, n = 0, 0
    while at < len(data):
        if len(data) - at < 12:
            sys.exit(f"{path}: record {n}: cut short")
        header = data[at:at + 8]
        (length,) = struct.unpack("<Q", header)
        (header_crc,) = struct.unpack("<I", data[at + 8:at + 12])
        if header_crc != masked(header):
            sys.exit(f"{path}: record {n}: the length's CRC does not match")
        body = data[at + 12:at + 12 + length]
        if len(body) != length or len(data) < at + 16 + length:
            sys.exit(f"{path}: record {n}: cut short")
        (body_crc,) = struct.unpack("<I", data[at + 12 + length:at + 16 + length])
        if body_crc != masked(body):
            sys.exit(f"{path}: record {n}: the data's CRC does not match")
        event = Event()
        event.ParseFromString(body)
        out = {"step": event.step, "wall_time": event.wall_time, "scalars": {}, "images": {}}
        if event.file_version:
            out["file_version"] = event.file_version
        if event.HasField("session_log"):
            out["session_log"] = event.session_log.status
        for v in event.summary.value:
            if v.HasField("image"):
                png = v.image.encoded_image_string
                out["images"][v.tag] = {"height": v.image.height, "width": v.image.width,
                                        "colorspace": v.image.colorspace, "png_bytes": len(png),
                                        "png_crc32": zlib.crc32(png)}
            else:
                out["scalars"][v.tag] = v.simple_value
        print(json.dumps(out))
        at += 16 + length
        n += 1


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
