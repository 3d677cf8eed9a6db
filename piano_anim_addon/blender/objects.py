"""How this package creates its objects: tagged with the custom property ``piano_anim``
(what marks an object as ours) and linked into the performance's collection."""

import bpy


def new_object(name, data, collection, parent=None):
    obj = bpy.data.objects.new(name, data)
    obj["piano_anim"] = True
    collection.objects.link(obj)
    if parent is not None:
        obj.parent = parent
    return obj
