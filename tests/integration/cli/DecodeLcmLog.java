// Decodes every event of an LCM log with the Java classes of tunesim-types.jar, the way
// lcm-spy does (class by fingerprint, then its byte[] constructor), and prints one line per
// channel: "<channel> <class or ?> <decoded> <failed>". Run with the single-file launcher:
//   java -cp /usr/share/java/lcm.jar:build/msgs/tunesim-types.jar DecodeLcmLog.java LOG JAR
import java.io.DataInputStream;
import java.io.ByteArrayInputStream;
import java.io.EOFException;
import java.util.Enumeration;
import java.util.Map;
import java.util.TreeMap;
import java.util.HashMap;
import java.util.jar.JarEntry;
import java.util.jar.JarFile;

public class DecodeLcmLog {
  public static void main(String[] args) throws Exception {
    Map<Long, Class<?>> byFingerprint = new HashMap<>();
    try (JarFile jar = new JarFile(args[1])) {
      for (Enumeration<JarEntry> e = jar.entries(); e.hasMoreElements();) {
        String name = e.nextElement().getName();
        if (!name.endsWith(".class") || name.contains("$")) continue;
        Class<?> c = Class.forName(name.replace('/', '.').replace(".class", ""));
        if (!lcm.lcm.LCMEncodable.class.isAssignableFrom(c)) continue;
        byFingerprint.put(c.getField("LCM_FINGERPRINT").getLong(null), c);
      }
    }
    Map<String, int[]> counts = new TreeMap<>();
    Map<String, String> types = new TreeMap<>();
    lcm.logging.Log log = new lcm.logging.Log(args[0], "r");
    while (true) {
      lcm.logging.Log.Event ev;
      try {
        ev = log.readNext();
      } catch (EOFException eof) {
        break;
      }
      int[] n = counts.computeIfAbsent(ev.channel, k -> new int[2]);
      try {
        long fp = new DataInputStream(new ByteArrayInputStream(ev.data)).readLong();
        Class<?> c = byFingerprint.get(fp);
        if (c == null) throw new Exception("unknown fingerprint");
        c.getConstructor(byte[].class).newInstance((Object) ev.data);
        types.put(ev.channel, c.getName());
        n[0]++;
      } catch (Exception ex) {
        n[1]++;
      }
    }
    for (Map.Entry<String, int[]> e : counts.entrySet())
      System.out.println(e.getKey() + " " + types.getOrDefault(e.getKey(), "?") + " " + e.getValue()[0] + " " + e.getValue()[1]);
  }
}
